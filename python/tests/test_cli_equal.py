"""The package against the CLI built from the same checkout: the same summary dict as
`run --json`, the same trajectory and events as `run --out`, the same plan as `plan --json`."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import hopsim
from conftest import ROOT, SCENES


def _csv(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


def _ids(p):
    return p.stem


@pytest.mark.parametrize("model", hopsim.MODELS)
@pytest.mark.parametrize("path", SCENES, ids=_ids)
def test_summary_equals_cli_json(cli, path, model):
    proc = cli("run", str(path), "--model", model, "--json")
    scene = hopsim.load_scene(path)
    if proc.returncode != 0:
        with pytest.raises((hopsim.SimulationError, hopsim.SceneError)) as err:
            hopsim.run(scene, model)
        assert proc.stderr.strip() == f"error: {err.value}"
        return
    assert hopsim.run(scene, model).summary == json.loads(proc.stdout)


# Three stance scenes: a scene that starts in flight (`drop_*`) has no stride to reduce.
STANCE = [p for p in SCENES if "start_height" not in p.read_text()][:3]


@pytest.mark.parametrize("model", ["reduced", "engine"])
@pytest.mark.parametrize("path", STANCE, ids=_ids)
def test_trajectory_and_events_equal_cli_csv(cli, tmp_path, path, model):
    proc = cli("run", str(path), "--model", model, "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    result = hopsim.run(hopsim.load_scene(path), model)
    header, *rows = _csv(tmp_path / "trajectory.csv")
    assert list(result.trajectory.columns) == header
    # The CSV holds Rust's shortest round-trip digits, which Python's float() reads back exactly.
    expected = np.array([[float(c) for c in r] for r in rows])
    np.testing.assert_array_equal(result.trajectory.to_numpy(), expected)
    header, *rows = _csv(tmp_path / "events.csv")
    assert list(result.events.columns) == header == ["time_s", "kind", "detail"]
    assert result.events_list == [(float(t), k, d) for t, k, d in rows]


def test_overrides_equal_cli_set(cli):
    path = ROOT / "scenes" / "hedgehog_phobos.ron"
    overrides = {"maneuver.flywheel_rpm": 3000.0, "environment.slope_deg": 15,
                 "maneuver.brake": "Impulsive", "simulation.initial_penetration": 1.0e-4}
    args = []
    for k, v in overrides.items():
        args += ["--set", f"{k}={'Some(1.0e-4)' if k.endswith('penetration') else v}"]
    proc = cli("run", str(path), "--json", *args)
    assert proc.returncode == 0, proc.stderr
    scene = hopsim.load_scene(path, overrides)
    assert hopsim.run(scene).summary == json.loads(proc.stdout)
    assert hopsim.load_scene(path).with_overrides(overrides).to_dict() == scene.to_dict()


@pytest.mark.parametrize("model", ["analytic", "reduced"])
def test_plan_equals_cli_json(cli, model):
    path = ROOT / "scenes" / "hedgehog_phobos_impulsive.ron"
    proc = cli("plan", str(path), "--distance", "50", "--model", model, "--json")
    assert proc.returncode == 0, proc.stderr
    plan = hopsim.plan(hopsim.load_scene(path), 50.0, model=model)
    assert plan.summary == json.loads(proc.stdout)
    assert plan.flywheel_rpm == plan.summary["flywheel_rpm"]


def test_ron_text_equals_file():
    path = ROOT / "scenes" / "hedgehog_phobos.ron"
    from_text = hopsim.load_scene(path.read_text())
    assert from_text.origin == "<text>"
    assert hopsim.run(from_text).summary == hopsim.run(hopsim.load_scene(path)).summary
    again = hopsim.load_scene(from_text.to_ron())
    assert again.to_dict() == from_text.to_dict()
