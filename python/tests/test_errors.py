"""Bad input raises a Python exception whose message is the CLI's error message (the field, its
value and the allowed range; file:line:col for a parse error)."""

from __future__ import annotations

import pytest

import hopsim
from conftest import ROOT

SCENE = ROOT / "scenes" / "hedgehog_phobos.ron"


def _cli_error(cli, *args):
    proc = cli(*args)
    assert proc.returncode != 0 and proc.stdout == ""
    return proc.stderr.strip().removeprefix("error: ")


@pytest.mark.parametrize(
    "path, value, words",
    [
        ("hopper.mass", "-1.0", ["hopper.mass", "-1", "> 0"]),
        ("environment.contact.friction", "-0.5", ["environment.contact.friction", "-0.5"]),
        ("maneuver.flywheel_rpm", "-10.0", ["maneuver.flywheel_rpm", "-10"]),
        ("environment.gravity", "0.0", ["environment.gravity", "0"]),
    ],
)
def test_out_of_range_field(cli, path, value, words):
    with pytest.raises(hopsim.SceneError) as err:
        hopsim.load_scene(SCENE, {path: float(value)})
    message = str(err.value)
    assert message == _cli_error(cli, "check", str(SCENE), "--set", f"{path}={value}")
    assert "out of range" in message
    for w in words:
        assert w in message
    assert isinstance(err.value, ValueError)
    assert err.value.fields == [path]
    assert err.value.value in message and err.value.allowed in message


def test_parse_error_names_line_and_column(tmp_path, cli):
    bad = tmp_path / "bad.ron"
    bad.write_text(SCENE.read_text().replace("mass: 2.3,", "mass: 2.3 oops,"))
    with pytest.raises(hopsim.SceneError) as err:
        hopsim.load_scene(bad)
    assert str(err.value) == _cli_error(cli, "check", str(bad))
    line = next(i for i, t in enumerate(bad.read_text().splitlines(), 1) if "oops" in t)
    assert str(err.value).startswith(f"{bad}:{line}:")
    assert (err.value.file, err.value.line) == (str(bad), line)
    assert str(err.value).startswith(f"{bad}:{line}:{err.value.col}: ")


def test_ron_text_errors_are_located():
    with pytest.raises(hopsim.SceneError, match=r"^<text>:2:\d+: "):
        hopsim.load_scene("Scene(\n  name: 3,\n)")


def test_unknown_override_path(cli):
    with pytest.raises(hopsim.SceneError) as err:
        hopsim.load_scene(SCENE, {"hopper.wings": 2.0})
    assert str(err.value) == _cli_error(cli, "check", str(SCENE), "--set", "hopper.wings=2.0")


def test_missing_file():
    with pytest.raises(hopsim.SceneError, match="no_such_scene.ron"):
        hopsim.load_scene(ROOT / "no_such_scene.ron")


def test_unknown_model():
    with pytest.raises(ValueError, match="unknown model `rigid`"):
        hopsim.run(hopsim.load_scene(SCENE), model="rigid")


def test_override_of_unsupported_type():
    with pytest.raises(TypeError, match="maneuver.brake"):
        hopsim.load_scene(SCENE, {"maneuver.brake": {"Constant": 2.0}})


@pytest.mark.parametrize("distance", [-1.0, 0.0, float("nan")])
def test_plan_distance_out_of_range(cli, distance):
    with pytest.raises(hopsim.SceneError) as err:
        hopsim.plan(hopsim.load_scene(SCENE), distance)
    assert str(err.value) == _cli_error(cli, "plan", str(SCENE), f"--distance={distance}")


def test_rule_over_two_fields(cli):
    overrides = {"hopper.spike_angle_deg": 80.0, "environment.slope_deg": 15.0}
    with pytest.raises(hopsim.SceneError) as err:
        hopsim.load_scene(SCENE, overrides)
    args = [a for k, v in overrides.items() for a in ("--set", f"{k}={v}")]
    assert str(err.value) == _cli_error(cli, "check", str(SCENE), *args)
    assert "hopper.spike_angle_deg, environment.slope_deg" in str(err.value)
