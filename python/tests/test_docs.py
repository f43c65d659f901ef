"""The package's documentation: every public name has a docstring, the type stubs cover the
compiled module, and the Python example of the README and of the book's Python page run."""

from __future__ import annotations

import contextlib
import inspect
import io
import os
import re

import hopsim
from hopsim import _hopsim

from conftest import ROOT


def test_every_public_name_has_a_docstring():
    missing = []
    for name in hopsim.__all__:
        obj = getattr(hopsim, name)
        if name == "MODELS":
            continue
        if not (inspect.getdoc(obj) or "").strip():
            missing.append(name)
        if inspect.isclass(obj):
            for attr, member in vars(obj).items():
                if attr.startswith("_") or not (callable(member) or isinstance(member, property)):
                    continue
                if not (inspect.getdoc(member) or "").strip():
                    missing.append(f"{name}.{attr}")
    assert not missing, f"no docstring: {missing}"


def test_the_stubs_declare_every_function_of_the_compiled_module():
    stubs = (ROOT / "python" / "hopsim" / "_hopsim.pyi").read_text(encoding="utf-8")
    declared = set(re.findall(r"^(?:def|class) (\w+)", stubs, re.M))
    compiled = {n for n in dir(_hopsim) if not n.startswith("_")}
    assert compiled <= declared, f"not in _hopsim.pyi: {sorted(compiled - declared)}"


def _python_blocks(path):
    text = path.read_text(encoding="utf-8")
    return re.findall(r"^```python\n(.*?)^```", text, re.M | re.S)


def _run_block(code: str):
    out = io.StringIO()
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        with contextlib.redirect_stdout(out):
            exec(compile(code, "<doc>", "exec"), {})
    finally:
        os.chdir(cwd)
    return out.getvalue()


def test_the_readme_example_runs_and_prints_the_cli_figures(cli):
    (block,) = _python_blocks(ROOT / "README.md")
    printed = _run_block(block).splitlines()
    proc = cli("run", "scenes/hedgehog_phobos.ron", "--model", "engine", "--json",
               "--set", "maneuver.flywheel_rpm=3000.0")
    import json

    assert float(printed[0]) == json.loads(proc.stdout)["range_flat_m"]
    assert "hopper.mass = -1 is out of range: > 0" in printed[-1]


def test_the_book_python_page_examples_run():
    blocks = _python_blocks(ROOT / "docs" / "src" / "python.md")
    assert blocks
    for block in blocks:
        _run_block(block)
