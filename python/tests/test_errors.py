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
    with pytest.raises(ValueError, match="^robot.tool: "):
        oaca.Robot.from_urdf(UR5, tool="no_such_link")
    with pytest.raises(ValueError, match="^robot.tool_offset: "):
        oaca.Robot.from_urdf(UR5, tool_offset=(0.0, math.nan, 0.0))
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


def test_a_config_that_nests_for_ever_is_refused():
    loop = []
    loop.append(loop)
    deep = [1.0]
    for _ in range(100_000):
        deep = [deep]
    for points in (loop, deep):
        with pytest.raises(ValueError, match="nest more than 32 levels deep"):
            oaca.run({"name": "x", "trajectory": {"kind": "waypoints", "points": points}})
    # A bound is a number or a flat list: a nested one is refused before any depth matters.
    with pytest.raises(ValueError, match="^controller.accel_bound: expected a number or a list"):
        oaca.Controller(oaca.Robot.two_link(), alpha=10.0, period=1e-3, accel_bound=loop)
    # numpy's booleans are booleans, as Python's are.
    config = {"name": "x", "duration": 0.1, "controller": {"kind": "oaca", "alpha": np.True_},
              "trajectory": {"kind": "waypoints", "points": [[0.0, 0.1, 0.2]]}}
    with pytest.raises(ValueError, match="^controller.alpha: invalid type: boolean"):
        oaca.run(config)


def test_urdfs_that_would_crash_a_parser_or_control_nothing_are_refused(tmp_path):
    deep = tmp_path / "deep.urdf"
    deep.write_text('<robot name="x"><link name="base">' + "<a>" * 20000 + "</a>" * 20000
                    + "</link></robot>")
    with pytest.raises(ValueError, match="nest more than 64 levels deep"):
        oaca.Robot.from_urdf(deep)
    still = tmp_path / "still.urdf"
    still.write_text('<robot name="s"><link name="base"/></robot>')
    with pytest.raises(ValueError, match="no moving joint"):
        oaca.Robot.from_urdf(still)


def test_integer_arguments_out_of_range_get_the_command_line_s_answer(tmp_path):
    sweep = EXAMPLES.parent / "studies" / "ruckig.toml"
    for shard in [(1, -1), (-1, 2), (1, 2**64), (2**70, 2**71)]:
        with pytest.raises(ValueError, match="^shard: .* is not K/N with 1 ≤ K ≤ N"):
            oaca.sweep(sweep, shard=shard)
    for jobs in [-1, 0, 2**64, 70000]:
        with pytest.raises(ValueError, match="^jobs: must be 1 to 65535"):
            oaca.sweep(sweep, jobs=jobs)
    for bad in [(1.0, 2), (True, 2)]:
        with pytest.raises(TypeError, match="^shard: must be an integer"):
            oaca.sweep(sweep, shard=bad)
    with pytest.raises(ValueError, match="^out: must be a directory path"):
        oaca.sweep(sweep, out="")
    with pytest.raises(ValueError, match="^out: must be a directory path"):
        oaca.run(EXAMPLES / "fig10_discontinuous.toml", out="")


def test_a_broadcast_view_too_large_to_copy_is_a_memory_error():
    huge = np.broadcast_to(np.float64(0.0), (10**11,))
    with pytest.raises(MemoryError):
        oaca.Oaca(40.0, 1e-3).update_many(huge, huge)
    q = np.broadcast_to(np.zeros(2), (10**11, 2))
    with pytest.raises(MemoryError):
        oaca.Robot.two_link().rnea(q, q, q)


def test_numpy_scalars_are_their_python_counterparts(tmp_path):
    sweep = tmp_path / "s.toml"
    sweep.write_text(f'name = "s"\nbase = "{(EXAMPLES / "fig10_discontinuous.toml").as_posix()}"\n'
                     '[[axis]]\nkey = "duration"\nvalues = [0.01]\n'
                     '[[axis]]\nkey = "controller.alpha"\nvalues = [10.0, 20.0]\n')
    a = oaca.sweep(sweep, shard=(np.int64(1), np.uint8(2)), jobs=np.int32(1))
    assert a.equals(oaca.sweep(sweep, shard=(1, 2), jobs=1))
    with pytest.raises(TypeError, match="^shard: must be an integer, got bool"):
        oaca.sweep(sweep, shard=(np.True_, 2))
    config = {"name": "x", "duration": 0.1, "controller": {"kind": "oaca", "alpha": np.complex128(30)},
              "trajectory": {"kind": "waypoints", "points": [[0.0, 0.1, 0.2]]}}
    with pytest.raises(TypeError, match="^controller.alpha: a complex128 has no value in a config"):
        oaca.run(config)


def test_an_array_numpy_cannot_convert_names_its_argument():
    robot = oaca.Robot.from_urdf(UR5)
    ctl = oaca.Controller(robot, alpha=30.0, period=1e-3)
    q = np.zeros(6)
    with pytest.raises(TypeError, match="(?s)^could not convert string to float.*'dq'"):
        ctl.update(q, "x", q, q, q)
    with pytest.raises(TypeError, match="(?s)too large.*'q'"):
        robot.rnea([2**1100] * 6, q, q)
