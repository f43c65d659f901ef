"""Shared fixtures: the repository's root, its shipped scenes and the CLI built from it."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENES = sorted((ROOT / "scenes").glob("*.ron"))


def _cli() -> Path:
    """The release CLI of this checkout: $HOPSIM_BIN, else <target>/release/hopsim brought up to
    date by cargo (a no-op after CI's own release build; the target folder honours
    CARGO_TARGET_DIR)."""
    if "HOPSIM_BIN" in os.environ:
        return Path(os.environ["HOPSIM_BIN"])
    subprocess.run(["cargo", "build", "--release", "--bin", "hopsim"], cwd=ROOT, check=True)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return target / "release" / "hopsim"


@pytest.fixture(scope="session")
def cli():
    """Runs the CLI with the given arguments from the repository's root; returns the process."""
    binary = _cli()

    def call(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([str(binary), *args], cwd=ROOT, capture_output=True, text=True)

    return call


def interrupt(statement: str, timeout: float = 300.0):
    """Runs `import hopsim; STATEMENT` in a child Python and sends it SIGINT 0.5 s after it
    says it starts; returns its stdout, stderr, exit status and the seconds from the signal to
    its exit. stdout holds `done` if the statement returned."""
    code = f"import hopsim, pandas; print('start', flush=True); {statement}; print('done', flush=True)"
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline() == "start\n"
    time.sleep(0.5)
    start = time.monotonic()
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=timeout)
    return stdout, stderr, proc.returncode, time.monotonic() - start
