"""oaca.run against `oaca run`, and oaca.Controller against the simulator's controller.

Both sides run the same Rust code, so they must agree exactly (tolerance 0): the summary's
every metric, the run.csv columns and files byte for byte, and, fed the recorded states,
the cycle API's torques and laws.
"""

import json
import math

import numpy as np
import pytest

import oaca
from conftest import EXAMPLES, UR5, longest_pause

CONFIGS = [
    "ur5_joint_steps.toml",  # URDF limits kept by OACA
    "fig10_discontinuous.toml",  # the article's arm
    "ur5_joint_steps_ruckig.toml",  # a shaped reference: raw targets in the series
    "panda_task_circle.toml",  # task space, a redundant arm
]


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [line.strip().split(",") for line in f]
    return header, rows


def column(rows, j):
    return np.array([float(r[j]) for r in rows])


@pytest.mark.parametrize("name", CONFIGS)
def test_run_gives_what_the_command_line_gives(oaca_cli, tmp_path, name):
    config = EXAMPLES / name
    oaca_cli("run", config, "--out", tmp_path / "cli")
    series, summary = oaca.run(config, out=tmp_path / "py")
    with open(tmp_path / "cli" / "summary.json") as f:
        assert summary == json.load(f)
    for file in ("run.csv", "summary.json"):
        assert (tmp_path / "py" / file).read_bytes() == (tmp_path / "cli" / file).read_bytes()
    # The series are run.csv's columns.
    header, rows = read_csv(tmp_path / "cli" / "run.csv")
    n = len(rows)
    assert series["t"].shape == (n,) and series["laws"].dtype == np.uint8
    np.testing.assert_array_equal(series["t"], column(rows, 0))
    for j, name_ in enumerate(header):
        if name_.startswith("law"):
            laws = oaca.law_names(series["laws"][:, int(name_[3:]) - 1])
            assert list(laws) == [r[j] for r in rows]
            continue
        base = name_.rstrip("0123456789")
        if base in ("q", "dq", "tau", "tau_cmd"):
            values = series[base][:, int(name_[len(base):]) - 1]
        elif name_ in ("x", "y", "z"):
            values = series["x"][:, "xyz".index(name_)]
        elif name_.endswith("_ref") or name_.endswith("_target"):
            stem, _, kind = name_.rpartition("_")
            if stem in ("x", "y", "z"):
                values = series[f"x_{kind}"][:, "xyz".index(stem)]
            else:
                values = series[f"q_{kind}"][:, int(stem[1:]) - 1]
        elif name_ == "t":
            continue
        else:
            raise AssertionError(f"unexpected column {name_}")
        np.testing.assert_array_equal(values, column(rows, j), err_msg=name_)
    assert ("q_target" in series) == ("ruckig" in name)


def test_a_dict_config_is_the_toml_file():
    tomllib = pytest.importorskip("tomllib")
    path = EXAMPLES / "ur5_joint_steps.toml"
    config = tomllib.loads(path.read_text())
    # Relative paths in a dict are the working directory's.
    config["robot"]["urdf"] = UR5
    config["trajectory"]["points"] = np.array(config["trajectory"]["points"])
    _, from_file = oaca.run(path)
    series, from_dict = oaca.run(config)
    assert from_dict == from_file
    assert series["joint_names"] == oaca.Robot.from_urdf(UR5).joint_names


def test_a_run_releases_the_gil(tmp_path):
    """While runs compute and write their files, Python threads go on: the longest pause of
    a thread that only counts is far shorter than the runs."""
    path = EXAMPLES / "ur5_joint_steps.toml"
    pause, elapsed = longest_pause(lambda: [oaca.run(path) for _ in range(3)])
    assert pause < elapsed / 6, (pause, elapsed)
    pause, elapsed = longest_pause(lambda: oaca.run(path, out=tmp_path / "out"))
    assert pause < elapsed / 4, (pause, elapsed)


HOLD_STEPS = [
    # (config, controller kind, Controller keywords beyond alpha and period)
    ("ur5_joint_steps.toml", "oaca", {}),
    ("ur5_joint_steps.toml", "pd", {}),
    ("ur5_joint_steps.toml", "ij-pid", {}),
    ("fig10_discontinuous.toml", "oaca", {}),
    ("fig10_discontinuous.toml", "oaca", {"accel_bound": 50.0, "margin": 0.2}),
    ("ur5_joint_steps.toml", "oaca", {"plan_floor": True, "disturbance": 0.2}),
]


@pytest.mark.parametrize("name, kind, extra", HOLD_STEPS)
def test_the_cycle_api_is_the_simulator_s_controller(tmp_path, name, kind, extra):
    """Fed the states a run recorded, Controller.update gives the run's commands and laws
    exactly. The references are held steps, so their rate and acceleration are zero."""
    tomllib = pytest.importorskip("tomllib")
    path = EXAMPLES / name
    config = tomllib.loads(path.read_text())
    # A config's bound is a list: one for every axis.
    config["controller"].update(kind=kind, **{k: [v] if k == "accel_bound" else v
                                              for k, v in extra.items()})
    if "robot" in config:
        config["robot"]["urdf"] = UR5
        robot = oaca.Robot.from_urdf(UR5)
    else:
        robot = oaca.Robot.two_link()
    series, summary = oaca.run(config)
    assert summary["controller"] == kind
    posture = series["q_ref"][0] if kind.startswith("ij") else None
    ctl = oaca.Controller(robot, kind, alpha=config["controller"]["alpha"],
                          period=config["period"], posture=posture, **extra)
    assert (ctl.kind, ctl.space, ctl.dof, ctl.axes) == (kind, "joint", robot.nv, robot.nv)
    zero = np.zeros(robot.nv)
    names = oaca.law_names(series["laws"])
    # The last sample's command is never held.
    for k in range(len(series["t"]) - 1):
        tau, laws = ctl.update(series["q"][k], series["dq"][k], series["q_ref"][k], zero, zero)
        np.testing.assert_array_equal(tau, series["tau_cmd"][k], err_msg=f"sample {k}")
        assert laws == tuple(names[k]), f"sample {k}"


def test_controller_errors_name_the_problem():
    robot = oaca.Robot.from_urdf(UR5)
    ctl = oaca.Controller(robot, alpha=30.0, period=1e-3)
    q = np.zeros(6)
    with pytest.raises(ValueError, match="^q: the joint position has 5 values, the controller needs 6"):
        ctl.update(q[:5], q, q, q, q)
    with pytest.raises(ValueError, match="^ref_vel: the reference velocity is not finite"):
        ctl.update(q, q, q, q + math.nan, q)
    with pytest.raises((TypeError, ValueError), match="q"):
        ctl.update("q", q, q, q, q)
    with pytest.raises(ValueError, match=r"q must be a vector, got shape \(2, 6\)"):
        ctl.update(np.zeros((2, 6)), q, q, q, q)
    for kwargs, message in [
        ({"kind": "mpc"}, "controller.kind: unknown variant `mpc`"),
        ({"alpha": 2000.0}, "controller.alpha: α h = 2 must be at most 1"),
        ({"period": -1.0}, "period: must be"),
        ({"space": "cartesian"}, "controller.space: unknown variant `cartesian`"),
        ({"accel_bound": [1.0, 2.0]}, "controller.accel_bound: needs 1 or 6 values, got 2"),
        ({"kind": "pd", "margin": 0.1}, "controller.margin: applies to OACA only"),
        ({"limits": {"torque": [1.0]}}, "limits.torque: needs 6 values, one per joint, got 1"),
        ({"limits": {"speed": "urdf"}}, "limits.speed: unknown field `speed`"),
        ({"kind": "ij-pd"}, "posture: an independent-joint controller needs the joint posture"),
        ({"posture": [0.0] * 5, "kind": "ij-pd"}, "posture: needs 6 values, got 5"),
        ({"damping": 0.1}, "controller.damping: applies to task space only"),
        ({"kind": "pd", "plan_floor": True}, "controller.plan_floor: applies to joint-space OACA only"),
        ({"space": "task", "plan_floor": True}, "controller.plan_floor: applies to joint-space OACA only"),
    ]:
        args = {"alpha": 30.0, "period": 1e-3, **kwargs}
        with pytest.raises(ValueError, match=message.replace("(", r"\(")):
            oaca.Controller(robot, **args)
    panda = oaca.Robot.from_urdf(UR5.parent / "panda.urdf")
    with pytest.raises(ValueError, match="posture: task-space control of a redundant arm"):
        oaca.Controller(panda, alpha=10.0, period=1e-3, space="task")
    ctl = oaca.Controller(panda, alpha=10.0, period=1e-3, space="task", posture=np.zeros(9))
    assert (ctl.dof, ctl.axes) == (9, 3)


def test_reset_forgets_the_periods_so_far():
    """reset() makes a used controller new: replayed from the start, the states of a stop
    give the same torques and laws as the first time, and a fresh controller's first."""
    robot = oaca.Robot.two_link()
    used = oaca.Controller(robot, alpha=40.0, period=1e-3, position_tolerance=0.0)
    fresh = oaca.Controller(robot, alpha=40.0, period=1e-3, position_tolerance=0.0)
    ref, zero = np.array([0.5, 0.5]), np.zeros(2)
    # An approach inside the overshoot region on both joints, to the stop's last period.
    q, dq = ref - 0.01, np.array([2.0, 2.0])
    series = []
    for _ in range(40):
        tau, laws = used.update(q, dq, ref, zero, zero)
        series.append((q.copy(), dq.copy(), tau, laws))
        qdd = robot.aba(q, dq, tau)
        q, dq = q + dq * 1e-3 + 0.5 * qdd * 1e-6, dq + qdd * 1e-3
    assert any("stop" in laws or "cea" in laws for *_, laws in series)
    used.reset()
    for q, dq, tau, laws in series:
        again, again_laws = used.update(q, dq, ref, zero, zero)
        np.testing.assert_array_equal(again, tau)
        assert again_laws == laws
    first = series[0]
    np.testing.assert_array_equal(fresh.update(first[0], first[1], ref, zero, zero)[0], first[2])
