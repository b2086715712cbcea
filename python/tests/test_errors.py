"""Bad input raises ValueError or TypeError with the command line's message, and never
takes the interpreter down."""

import math

import numpy as np
import pytest

import oaca
from conftest import EXAMPLES, UR5

GOOD = """
name = "bad"
duration = 0.2
period = 0.001
[robot]
urdf = "{urdf}"
[controller]
kind = "oaca"
alpha = 30.0
[trajectory]
kind = "waypoints"
interpolation = "hold"
points = [[0.0, 0.0, -1.2, 1.6, -1.97, -1.57, 0.0]]
"""

BAD = [
    # (replace this, with that)
    ('alpha = 30.0', 'alpha = 30.0\ngain = 2.0'),  # an unknown key
    ('alpha = 30.0', 'alpha = nan'),
    ('alpha = 30.0', 'alpha = "fast"'),
    ('kind = "oaca"', 'kind = "mpc"'),
    ('[0.0, 0.0, -1.2, 1.6, -1.97, -1.57, 0.0]', '[0.0, 0.0, -1.2]'),  # wrong length
    ('[0.0, 0.0, -1.2, 1.6, -1.97, -1.57, 0.0]', '[0.0, 9.0, -1.2, 1.6, -1.97, -1.57, 0.0]'),
    ('duration = 0.2', 'duration = -1.0'),
    ('{urdf}', '{broken}'),  # a broken URDF
    ('{urdf}', '/nonexistent.urdf'),
    ('period = 0.001', 'period = 0.001\n[limits]\ntorque = [1.0, 2.0]'),
]


@pytest.mark.parametrize("old, new", BAD)
def test_a_bad_config_file_gives_the_command_line_s_message(oaca_cli, tmp_path, old, new):
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='x'><link name='a'/><joint name='j' type='revolute'>")
    text = GOOD.replace(old, new).format(urdf=UR5.as_posix(), broken=broken.as_posix())
    path = tmp_path / "bad.toml"
    path.write_text(text)
    cli = oaca_cli("run", path, "--out", tmp_path / "out", check=False)
    assert cli.returncode != 0
    with pytest.raises(ValueError) as e:
        oaca.run(path)
    assert cli.stderr.strip() == f"error: {e.value}"
    assert not (tmp_path / "out").exists()


def test_a_dict_config_names_the_key():
    tomllib = pytest.importorskip("tomllib")
    config = tomllib.loads(GOOD.format(urdf=UR5.as_posix()))
    config["controller"]["gain"] = 2.0
    with pytest.raises(ValueError, match="^controller.gain: unknown field `gain`"):
        oaca.run(config)
    del config["controller"]["gain"]
    config["controller"]["alpha"] = None
    with pytest.raises(TypeError, match="^controller.alpha: None has no value in a config"):
        oaca.run(config)
    config["controller"]["alpha"] = 30.0
    config["trajectory"]["points"] = [[0.0, 0.0, object(), 1.6, -1.97, -1.57, 0.0]]
    with pytest.raises(TypeError, match=r"^trajectory.points\[0\]\[2\]: a object has no value"):
        oaca.run(config)
    with pytest.raises(TypeError, match="^config: keys must be strings, got int"):
        oaca.run({1: 2})
    with pytest.raises(TypeError, match="config must be a path to a TOML file or a dict"):
        oaca.run(42)
    with pytest.raises(ValueError, match="cannot read"):
        oaca.run(EXAMPLES / "missing.toml")


def test_a_bad_urdf_is_refused(tmp_path):
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='x'><link name='a'/>")
    with pytest.raises(ValueError, match="robot.urdf"):
        oaca.Robot.from_urdf(broken)
    with pytest.raises(ValueError, match="robot.urdf"):
        oaca.Robot.from_urdf(tmp_path / "missing.urdf")
    with pytest.raises(ValueError, match="robot.tool"):
        oaca.Robot.from_urdf(UR5, tool="no_such_link")
    with pytest.raises((TypeError, ValueError), match="length 3"):
        oaca.Robot.from_urdf(UR5, gravity=(0.0, -9.81))
    with pytest.raises(ValueError, match="gravity"):
        oaca.Robot.two_link(gravity=-1.0)


def test_bad_arrays_are_refused_with_their_name():
    robot = oaca.Robot.from_urdf(UR5)
    q = np.zeros(6)
    cases = [
        (lambda: robot.rnea(q[:5], q, q), r"q must have shape \(6,\) or \(N, 6\), got \(5,\)"),
        (lambda: robot.rnea(q, np.zeros((2, 6)), q), "q is one vector and v is a batch of 2"),
        (lambda: robot.crba(np.zeros((2, 3, 6))), r"got \(2, 3, 6\)"),
        (lambda: robot.aba(q, q, q + math.inf), r"tau\[0\] is inf"),
        (lambda: robot.gravity(np.full((3, 6), 0.0) + [[0], [0], [math.nan]]), r"q\[2, 0\] is NaN"),
        (lambda: robot.fk(q, "nowhere"), "link: no link named"),
        (lambda: oaca.Robot.two_link().fk([0.0, 0.0], "base"), "link: the two-link arm has one frame"),
        (lambda: robot.limits({"torque": [1.0]}), "limits.torque: needs 6 values"),
    ]
    for call, message in cases:
        with pytest.raises(ValueError, match=message):
            call()
    with pytest.raises((TypeError, ValueError)):
        robot.rnea("q", q, q)
    with pytest.raises((TypeError, ValueError)):
        robot.rnea([[0.0, 1.0], [2.0]], q, q)


def test_the_limits_are_the_controller_s():
    robot = oaca.Robot.from_urdf(UR5)
    urdf = robot.limits()
    np.testing.assert_array_equal(urdf["torque"], [150, 150, 150, 28, 28, 28])
    assert np.all(urdf["lower"] < urdf["upper"])
    none = robot.limits({"torque": "none", "velocity": [1.0] * 6})
    assert np.all(np.isinf(none["torque"])) and np.all(none["velocity"] == 1.0)
    arm = oaca.Robot.two_link().limits()
    assert all(np.all(np.isinf(v)) for v in arm.values())
