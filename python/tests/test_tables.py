"""Tables: a sweep's DataFrame is results.csv (columns and values), whatever the thread count;
the trajectory's columns are the contract's; the numbers a scene gives follow the closed forms."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

import hopsim
from conftest import ROOT, interrupt

BASE_COLUMNS = ["t_s", "x_m", "y_m", "angle_deg", "vx_mps", "vy_mps", "rate_radps", "flywheel_rpm"]


def _csv(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


def _cell(text):
    """A CSV cell as the DataFrame holds it: a number, NaN for empty, or the text."""
    if text == "":
        return math.nan
    if text in ("true", "false"):
        return text == "true"
    try:
        return float(text)
    except ValueError:
        return text


def _same(a, b):
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


@pytest.mark.parametrize("name", ["fig4", "fig5_8"])
def test_sweep_is_results_csv(cli, tmp_path, name):
    path = ROOT / "scenes" / "paper" / f"{name}.ron"
    proc = cli("sweep", str(path), "--out", str(tmp_path / "cli"))
    assert proc.returncode == 0, proc.stderr
    header, *rows = _csv(tmp_path / "cli" / "results.csv")
    table = hopsim.sweep(path, jobs=2, out=tmp_path / "py")
    assert list(table.columns) == header
    assert len(table) == len(rows)
    for j, column in enumerate(header):
        values = table[column].tolist()
        bad = [i for i, r in enumerate(rows) if not _same(values[i], _cell(r[j]))]
        assert not bad, f"{column}: rows {bad[:5]} differ"
    for f in sorted((tmp_path / "cli").iterdir()):
        assert (tmp_path / "py" / f.name).read_bytes() == f.read_bytes(), f.name


def test_sweep_same_bytes_whatever_the_jobs(tmp_path):
    path = ROOT / "scenes" / "paper" / "fig4.ron"
    hopsim.sweep(path, jobs=1, out=tmp_path / "one")
    hopsim.sweep(path, jobs=2, out=tmp_path / "two")
    assert (tmp_path / "one" / "results.csv").read_bytes() == (tmp_path / "two" / "results.csv").read_bytes()


@pytest.mark.parametrize("model", ["reduced", "engine"])
def test_trajectory_columns(model):
    result = hopsim.run(hopsim.load_scene(ROOT / "scenes" / "hedgehog_phobos.ron"), model)
    assert result.trajectory_columns[:8] == BASE_COLUMNS
    assert list(result.trajectory.columns) == result.trajectory_columns
    assert result.trajectory_array.shape == (len(result.trajectory), len(BASE_COLUMNS) + len(
        result.trajectory_columns) - 8)
    assert list(result.events.columns) == ["time_s", "kind", "detail"]
    assert result.events["kind"].iloc[0] == "brake"
    assert np.all(np.diff(result.trajectory["t_s"].to_numpy()) > 0)
    if model == "engine":
        assert "energy_total_J" in result.trajectory_columns


def test_analytic_model_has_no_trajectory():
    result = hopsim.run(hopsim.load_scene(ROOT / "scenes" / "hedgehog_phobos.ron"), "analytic")
    assert len(result.trajectory) == 0
    assert result.summary["model"] == "analytic"


def test_impulsive_hop_follows_eq_29():
    """The impulsive hop of the Table 1 rover against Eq 28/29 and Eq 20 written out here from
    the scene's own fields: θ̇₀ = I_f ω_f / I_p, v = l θ̇₀ at the angle α + β."""
    scene = hopsim.load_scene(ROOT / "scenes" / "hedgehog_phobos_impulsive.ron",
                              {"maneuver.flywheel_rpm": 4000.0, "environment.slope_deg": 10.0})
    d = scene.to_dict()
    h, env = d["hopper"], d["environment"]
    l = h["spike_length"]
    i_p = h["inertia"] + h["mass"] * l * l
    rate = h["flywheel_inertia"] * 4000.0 * math.pi / 30.0 / i_p
    speed = l * rate
    gamma = math.radians(h["spike_angle_deg"] + env["slope_deg"])
    s = hopsim.run(scene, "analytic").summary
    # Closed forms evaluated twice in f64: agreement to rounding (1e-12 relative).
    assert s["hop_speed_mps"] == pytest.approx(speed, rel=1e-12)
    assert s["hop_angle_deg"] == pytest.approx(math.degrees(gamma), rel=1e-12)
    assert s["range_flat_m"] == pytest.approx(speed**2 * math.sin(2 * gamma) / env["gravity"], rel=1e-12)


def test_plan_then_run_hops_the_distance():
    """Eq 30 inverted by `plan`, then the analytic hop at that speed: back to the distance."""
    scene = hopsim.load_scene(ROOT / "scenes" / "hedgehog_phobos_impulsive.ron")
    plan = hopsim.plan(scene, 120.0)
    hop = hopsim.run(scene.with_overrides({"maneuver.flywheel_rpm": plan.flywheel_rpm}), "analytic")
    assert hop.summary["range_flat_m"] == pytest.approx(120.0, rel=1e-12)


def test_ctrl_c_interrupts_a_sweep_cleanly(tmp_path):
    """SIGINT while a sweep runs: KeyboardInterrupt, exit status non-zero, no output written.

    The library's sweep takes no cancel flag yet, so the exception comes when the sweep returns:
    150 engine runs (5 s here, 35 ms each) keep it running well past the signal, sent 0.5 s after the
    child says the sweep starts."""
    sweep = tmp_path / "long.ron"
    base = (ROOT / "scenes" / "hedgehog_phobos.ron").as_posix()
    sweep.write_text(f'Sweep(base: "{base}", models: [Engine], vary: [(path: "maneuver.flywheel_rpm", '
                     "values: Linear(from: 2000.0, to: 6000.0, n: 150))])")
    out = tmp_path / "out"
    stdout, stderr, status, _ = interrupt(f"hopsim.sweep({str(sweep)!r}, jobs=1, out={str(out)!r})")
    assert status != 0
    assert "KeyboardInterrupt" in stderr
    assert "done" not in stdout
    assert not out.exists()


def test_numpy_tables_without_pandas(monkeypatch):
    """Without pandas: the trajectory a 2-D array, the events a structured array, a sweep a dict
    of column -> array, with the same values as the DataFrames."""
    result = hopsim.run(hopsim.load_scene(ROOT / "scenes" / "hedgehog_phobos.ron"), "reduced")
    frame, events = result.trajectory, result.events
    table = hopsim.sweep(ROOT / "scenes" / "paper" / "fig4.ron")
    monkeypatch.setattr(hopsim, "_pandas", lambda: None)
    array = result.trajectory
    assert isinstance(array, np.ndarray) and array.shape == frame.shape
    np.testing.assert_array_equal(array, frame.to_numpy())
    rec = result.events
    assert rec.dtype.names == ("time_s", "kind", "detail")
    assert rec["kind"].tolist() == events["kind"].tolist()
    columns = hopsim.sweep(ROOT / "scenes" / "paper" / "fig4.ron")
    assert list(columns) == list(table.columns)
    np.testing.assert_array_equal(columns["flywheel_rpm"], table["flywheel_rpm"].to_numpy())
    assert columns["model"].tolist() == table["model"].tolist()


def test_traverse_tumbles_one_pitch_and_equals_the_cli(cli, tmp_path):
    """A goal one spike pitch ahead is reached by one tumble, which moves the centre of mass
    by 2 l sin α; the dict is the CLI's ``traverse --json``, and ``out`` writes its files."""
    path = ROOT / "scenes" / "landing_flat.ron"
    scene = hopsim.load_scene(path)
    params = json.loads(scene._to_json())["hopper"]
    length, alpha = params["spike_length"], math.radians(params["spike_angle_deg"])
    pitch, lead = 2 * length * math.sin(alpha), length * math.sin(alpha)
    goal = pitch - lead
    result = hopsim.traverse(scene, goal, tolerance=0.05, max_hops=2, out=tmp_path)
    assert result["reached"] and (result["hops"], result["tumbles"]) == (0, 1)
    moved = result["final_x_m"] - result["primitives"][0]["x_start_m"]
    # The tumble lands on the next pair within the contact's compliance: measured 1e-4 m off.
    assert abs(moved - pitch) < 1e-3, (moved, pitch)
    proc = cli("traverse", str(path), "--goal", repr(goal), "--tolerance", "0.05",
               "--max-hops", "2", "--json")
    assert proc.returncode == 0, proc.stderr
    assert result == json.loads(proc.stdout)
    # Beside the folder's own marker (``.hopsim-run``), as ``traverse --out`` writes.
    assert sorted(p.name for p in tmp_path.iterdir() if not p.name.startswith(".")) == [
        "summary.json", "trajectory.csv", "trajectory.svg"]
    with pytest.raises(hopsim.SceneError):
        hopsim.traverse(scene, goal, aim="dispersion")
