"""Monte Carlo studies from Python (against the CLI's files), the Dask example on a local
cluster of two workers, and the Fig 8 example."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import hopsim
from conftest import ROOT, interrupt

EXAMPLES = ROOT / "examples" / "python"


def _shipped_study():
    """The first shipped Monte Carlo study file (a RON file that opens with `MonteCarlo(`)."""
    for path in sorted(ROOT.glob("scenes/**/*.ron")):
        body = "\n".join(l for l in path.read_text().splitlines() if not l.lstrip().startswith("//"))
        if body.lstrip().startswith("MonteCarlo("):
            return path
    raise FileNotFoundError("no MonteCarlo(...) study under scenes/")


STUDY = _shipped_study()


def test_fig8_example(tmp_path):
    png = tmp_path / "fig.png"
    proc = subprocess.run([sys.executable, str(EXAMPLES / "fig8_and_dispersion.py"), "--out",
                           str(png), "--samples", "3"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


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


def test_montecarlo_shards_merge_to_the_single_run(tmp_path):
    single = hopsim.montecarlo(STUDY, samples=18, seed=3, jobs=1)
    dirs = [tmp_path / f"s{k}" for k in (1, 2, 3)]
    for k, d in enumerate(dirs, start=1):
        hopsim.montecarlo(STUDY, samples=18, seed=3, shard=f"{k}/3", out=d)
    merged = hopsim.merge(tmp_path / "merged", dirs)
    assert merged.samples_csv == single.samples_csv
    assert merged.statistics_json == single.statistics_json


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


def _long_study(tmp_path):
    base = (ROOT / "scenes" / "hedgehog_phobos.ron").as_posix()
    study = tmp_path / "long.ron"
    study.write_text(f'MonteCarlo(name: "long", base: "{base}", model: Engine, samples: 100000, '
                     'seed: 4, vary: [(path: "maneuver.flywheel_rpm", dist: Normal(mean: 5000.0, sd: 100.0))])')
    return study


def _interrupt(study, out, samples):
    return interrupt(f"hopsim.montecarlo({str(study)!r}, samples={samples}, jobs=1, out={str(out)!r})")


def test_ctrl_c_cancels_a_study(tmp_path):
    """SIGINT 0.5 s into a study of 100 000 engine samples (35 ms each here): KeyboardInterrupt
    within seconds, no samples.csv."""
    out = tmp_path / "out"
    stdout, stderr, status, seconds = _interrupt(_long_study(tmp_path), out, 100000)
    assert status != 0
    assert "KeyboardInterrupt" in stderr and "done" not in stdout
    # Polled every 50 ms; the running sample finishes first (35 ms): 10 s is ample margin.
    assert seconds < 10.0
    assert not (out / "samples.csv").exists()


def test_resume_after_ctrl_c_gives_the_uninterrupted_bytes(tmp_path):
    """60 engine samples (about 2 s) interrupted after 0.5 s, then resumed: the same samples.csv
    and statistics.json as a run that was never interrupted."""
    study = _long_study(tmp_path)
    out = tmp_path / "out"
    _, stderr, status, _ = _interrupt(study, out, 60)
    assert status != 0 and "KeyboardInterrupt" in stderr
    resumed = hopsim.montecarlo(study, samples=60, jobs=2, out=out, resume=True)
    whole = hopsim.montecarlo(study, samples=60, jobs=2)
    assert resumed.samples_csv == whole.samples_csv
    assert resumed.statistics_json == whole.statistics_json


def test_ctrl_c_cancels_a_sweep(tmp_path):
    """SIGINT 0.5 s into a sweep of 10 000 engine hops (about three minutes on 2 cores): the
    sweep took no cancel flag and ran to the end before KeyboardInterrupt; now it stops within
    seconds."""
    base = (ROOT / "scenes" / "hedgehog_phobos.ron").as_posix()
    sweep = tmp_path / "long_sweep.ron"
    sweep.write_text(f'Sweep(name: "long", base: "{base}", models: [Engine], vary: ['
                     '(path: "maneuver.flywheel_rpm", values: Linear(from: 4000.0, to: 6000.0, n: 10000))])')
    stdout, stderr, status, seconds = interrupt(f"hopsim.sweep({str(sweep)!r}, jobs=2)")
    assert status != 0
    assert "KeyboardInterrupt" in stderr and "done" not in stdout
    # Polled every 50 ms; the running cases finish first (35 ms each): 10 s is ample margin.
    assert seconds < 10.0


def _failing_study(tmp_path, share):
    """An analytic study whose slow flywheels do not hop and whose weak brakes are refused."""
    base = (ROOT / "scenes" / "landing_flat.ron").resolve()
    path = tmp_path / f"failing_{share}.ron"
    path.write_text(
        f'MonteCarlo(name: "failing", base: "{base}", model: Analytic, samples: 60, seed: 5,\n'
        f"  max_failed_share: {share},\n"
        '  vary: [(path: "maneuver.flywheel_rpm", dist: Uniform(from: 0.0, to: 1500.0)),\n'
        '         (path: "maneuver.brake.torque", dist: Uniform(from: 0.0012, to: 0.02))])\n'
    )
    return path


def test_montecarlo_failures_by_kind_and_failed_share(tmp_path):
    lenient = hopsim.montecarlo(_failing_study(tmp_path, 1.0), jobs=1)
    failures = lenient.statistics["failures"]
    table = lenient.samples
    failed = [k for k in table["error_kind"] if isinstance(k, str) and k]
    assert failures["failed"] == len(failed) == lenient.statistics["failed"] > 0
    # Each kind's count is the number of rows that name it.
    for entry in failures["by_kind"]:
        assert entry["kind"] in ("invalid", "no_hop")
    assert sum(e["count"] for e in failures["by_kind"]) == len(failed)
    assert {e["kind"] for e in failures["by_kind"]} == set(failed)
    with pytest.raises(hopsim.StudyFailedError) as raised:
        hopsim.montecarlo(_failing_study(tmp_path, 0.0), jobs=1)
    assert raised.value.result.statistics["failures"]["exceeded"] is True
    with pytest.raises(hopsim.SimulationError, match="fail-fast"):
        hopsim.montecarlo(_failing_study(tmp_path, 1.0), jobs=1, fail_fast=True)


def _analytic_study(tmp_path, name, samples, seed, rest):
    """A study file of the analytic model on the flat landing scene: its header, then `rest`
    (its fields from `set` or `design` on, and the closing parenthesis)."""
    base = (ROOT / "scenes" / "landing_flat.ron").resolve()
    path = tmp_path / f"{name}.ron"
    path.write_text(
        f'MonteCarlo(name: "{name}", base: "{base}", model: Analytic, samples: {samples}, '
        f"seed: {seed},\n" + rest
    )
    return path


def test_montecarlo_sensitivity_of_a_sobol_design(tmp_path):
    """The analytic flat range reads the flywheel speed and not the start: the start's
    indices are exactly 0, the speed's rank correlation near 1."""
    path = _analytic_study(
        tmp_path, "sobol", 400, 3,
        "  design: Sobol(bootstrap: 50),\n"
        '  vary: [(path: "maneuver.flywheel_rpm", dist: Normal(mean: 1500.0, sd: 150.0)),\n'
        '         (path: "environment.start_x", dist: Uniform(from: -1.0, to: 1.0))])\n',
    )
    sensitivity = hopsim.montecarlo(path, jobs=1).statistics["sensitivity"]
    rank = sensitivity["rank_correlation"]["range_flat_m"]
    assert rank["maneuver.flywheel_rpm"]["rho"] > 0.99
    start = sensitivity["sobol"]["indices"]["range_flat_m"]["environment.start_x"]
    assert (start["first_order"], start["total"]) == (0.0, 0.0)
    assert sensitivity["sobol"]["base_samples"] == 100


def test_montecarlo_convergence_stop_rule_and_kept_samples(tmp_path):
    """The convergence table ends at statistics.json's values; a width rule stops at a batch
    of 50 whose mean interval is narrower than 0.6 m and not at the batch before (the table's
    rows at n - 50); the kept samples are the two largest ranges, each summary its row."""
    path = _analytic_study(
        tmp_path, "stop", 2000, 11,
        '  set: [("maneuver.brake", "Impulsive")],\n'
        '  stop: Some(Width(output: "range_flat_m", statistic: "mean", width: 0.6, batch: 50)),\n'
        '  keep: [Largest(k: 2, output: "range_flat_m")],\n'
        '  vary: [(path: "maneuver.flywheel_rpm", dist: Normal(mean: 1500.0, sd: 150.0))])\n',
    )
    out = tmp_path / "out"
    stopped = hopsim.montecarlo(path, jobs=2, out=out)
    statistics = stopped.statistics
    stop, n = statistics["stop"], statistics["samples"]
    assert stop["stopped_by"] == "width" and stop["samples"] == n and n % 50 == 0 and n < 2000

    table = stopped.convergence
    assert list(table.columns) == ["output", "statistic", "n", "estimate", "low", "high"]
    assert (out / "convergence.csv").read_text() == stopped.convergence_csv
    mean = table[(table["output"] == "range_flat_m") & (table["statistic"] == "mean")]
    last = mean[mean["n"] == n].iloc[0]
    want = statistics["keys"]["range_flat_m"]
    assert last["estimate"] == pytest.approx(want["mean"], rel=1e-15)
    assert [last["low"], last["high"]] == pytest.approx(want["mean_ci95"], rel=1e-15)
    width = last["high"] - last["low"]
    assert width == pytest.approx(stop["width_reached"], rel=1e-12)
    assert width < 0.6
    before = mean[mean["n"] == n - 50]
    if len(before):
        assert (before["high"] - before["low"]).iloc[0] >= 0.6

    samples = stopped.samples
    largest = samples.sort_values(["range_flat_m", "sample"], ascending=[False, True]).head(2)
    for _, row in largest.iterrows():
        kept = out / "kept" / f"sample_{int(row['sample']):04d}"
        summary = json.loads((kept / "summary.json").read_text())
        assert summary["range_flat_m"] == pytest.approx(row["range_flat_m"], rel=1e-15)
    assert sorted(p.name for p in (out / "kept").iterdir()) == sorted(
        ["kept.csv"] + [f"sample_{int(s):04d}" for s in largest["sample"]]
    )
