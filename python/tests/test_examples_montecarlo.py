"""Monte Carlo studies from Python (against the CLI's files), the Dask example on a local
cluster of two workers, and the Fig 8 example."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import pytest

import hopsim
from conftest import ROOT

EXAMPLES = ROOT / "examples" / "python"


def _shipped_study():
    """The first shipped Monte Carlo study file (a RON file that opens with `MonteCarlo(`)."""
    for path in sorted(ROOT.glob("scenes/**/*.ron")):
        body = "\n".join(l for l in path.read_text().splitlines() if not l.lstrip().startswith("//"))
        if body.lstrip().startswith("MonteCarlo("):
            return path
    return None


STUDY = _shipped_study()
needs_montecarlo = pytest.mark.skipif(
    not hopsim._hopsim.HAS_MONTECARLO or STUDY is None,
    reason="built without the `montecarlo` feature, or no study file is shipped",
)


def test_fig8_example(tmp_path):
    png = tmp_path / "fig.png"
    proc = subprocess.run([sys.executable, str(EXAMPLES / "fig8_and_dispersion.py"), "--out",
                           str(png), "--samples", "10"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_montecarlo_without_the_feature_says_so():
    if hopsim._hopsim.HAS_MONTECARLO:
        pytest.skip("built with the `montecarlo` feature")
    with pytest.raises(NotImplementedError, match="montecarlo"):
        hopsim.montecarlo(ROOT / "scenes" / "hedgehog_phobos.ron")


@needs_montecarlo
def test_montecarlo_equals_cli_files(cli, tmp_path):
    proc = cli("montecarlo", str(STUDY), "--samples", "24", "--seed", "5", "--out", str(tmp_path / "cli"))
    assert proc.returncode == 0, proc.stderr
    result = hopsim.montecarlo(STUDY, samples=24, seed=5, jobs=2, out=tmp_path / "py")
    for name in ("samples.csv", "statistics.json"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert result.samples_csv.encode() == (tmp_path / "cli" / "samples.csv").read_bytes()
    header = (tmp_path / "cli" / "samples.csv").read_text().splitlines()[0].split(",")
    assert list(result.samples.columns) == header
    assert len(result.samples) == 24
    assert result.statistics == json.loads((tmp_path / "cli" / "statistics.json").read_text())


@needs_montecarlo
def test_montecarlo_shards_merge_to_the_single_run(tmp_path):
    single = hopsim.montecarlo(STUDY, samples=18, seed=3, jobs=1)
    dirs = [tmp_path / f"s{k}" for k in (1, 2, 3)]
    for k, d in enumerate(dirs, start=1):
        hopsim.montecarlo(STUDY, samples=18, seed=3, shard=f"{k}/3", out=d)
    merged = hopsim.merge(tmp_path / "merged", dirs)
    assert merged.samples_csv == single.samples_csv
    assert merged.statistics_json == single.statistics_json


@needs_montecarlo
def test_dask_example_on_two_local_workers(tmp_path):
    out = tmp_path / "dask"
    proc = subprocess.run([sys.executable, str(EXAMPLES / "dask_montecarlo.py"), str(STUDY),
                           "--workers", "2", "--samples", "30", "--seed", "11", "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in (out / "shards").iterdir()) == ["1", "2"]
    single = hopsim.montecarlo(STUDY, samples=30, seed=11, out=tmp_path / "single")
    assert (out / "merged" / "samples.csv").read_bytes() == single.samples_csv.encode()
    assert (out / "merged" / "statistics.json").read_bytes() == single.statistics_json.encode()


@needs_montecarlo
def test_ctrl_c_cancels_a_study(tmp_path):
    """SIGINT one second into a study of many samples: KeyboardInterrupt well before it could
    have finished, exit status non-zero."""
    code = f"import hopsim; hopsim.montecarlo({str(STUDY)!r}, samples=1_000_000, jobs=1)"
    proc = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE, text=True)
    time.sleep(1.5)
    assert proc.poll() is None
    start = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode != 0
    assert "KeyboardInterrupt" in stderr
    # The cancel flag is polled between samples; a sample of the study takes well under 10 s.
    assert time.monotonic() - start < 10.0
