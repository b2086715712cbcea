"""examples/python/mujoco_ur5.py: OACA and PD on a UR5 that MuJoCo simulates.

Needs mujoco (4.0.1) and matplotlib beside oaca; skipped without them.
"""

from __future__ import annotations

import importlib.util
import json
import pathlib
import subprocess
import sys

import pytest

REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLE = REPO_ROOT / "examples" / "python" / "mujoco_ur5.py"
CONFIG = REPO_ROOT / "examples" / "ur5_joint_steps.toml"


def load_example():
    """The example as a module (its top level imports numpy only)."""
    spec = importlib.util.spec_from_file_location("mujoco_ur5", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run_example(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(EXAMPLE), *args], capture_output=True,
                          text=True, stdin=subprocess.DEVNULL, timeout=600, cwd=REPO_ROOT)


def test_pd_overshoots_and_oaca_does_not_on_mujoco(tmp_path):
    pytest.importorskip("mujoco")
    pytest.importorskip("matplotlib")
    pytest.importorskip("oaca")
    figure = tmp_path / "mujoco_ur5.png"
    # 3.5 s: the reversal at 1.1 s (where PD overshoots) and the step at 3.0 s.
    p = run_example("--duration", "3.5", "--figure", str(figure), "--json")
    assert p.returncode == 0, f"stdout:\n{p.stdout}\nstderr:\n{p.stderr}"
    r = json.loads(p.stdout.strip().splitlines()[-1])
    assert r["ok"] is True
    ex = load_example()
    assert r["bound"] == pytest.approx(ex.BOUND)
    assert 1.5e-5 <= r["bound"] < 2e-5
    oaca, pd = r["overshoot"]["oaca"], r["overshoot"]["pd"]
    assert len(oaca) == len(pd) == 6
    assert max(oaca) <= r["bound"], oaca
    assert max(pd) > r["bound"], pd
    # PD's overshoot is not a rounding matter: well beyond the bound, on more than one joint.
    assert max(pd) > 100 * r["bound"], pd
    assert sum(o > r["bound"] for o in pd) >= 2, pd
    # The plant is our model up to the integrators' rounding and truncation.
    assert r["floor_q"] <= ex.FLOOR_Q and r["floor_v"] <= ex.FLOOR_V, r
    assert r["periods"] == 2 * 3500
    diff = r["model_difference"]
    assert diff["mass_matrix_relative"] < 1e-12 and diff["bias"] < 1e-9, diff
    assert diff["armature"] == diff["damping"] == diff["frictionloss"] == 0.0
    # Our own simulator (oaca.run) gives the same runs: MuJoCo is a plant we model.
    for kind in ("oaca", "pd"):
        own = r["own_simulator"][kind]
        assert own["samples"] == 3501
        assert own["q_difference"] < 1e-8, own
        assert max(abs(a - b) for a, b in zip(own["overshoot"], r["overshoot"][kind])) < 1e-9
    # OACA keeps the torque limits itself; PD asks for more and is clipped.
    limits = [150, 150, 150, 28, 28, 28]
    assert all(c <= lim * (1 + 1e-9) for c, lim in zip(r["peak_command"]["oaca"], limits))
    assert any(c > lim for c, lim in zip(r["peak_command"]["pd"], limits))
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert figure.stat().st_size > 20_000


def test_overshoot_is_the_projects():
    """The numpy port against the cases of crates/lab/src/metrics.rs's own test."""
    import numpy as np

    ex = load_example()
    t = np.arange(6.0)
    e = np.array([1.0, -0.2, 0.0, -1.0, 0.5, 0.1])
    assert ex.overshoot(e, t, np.array([])) == 1.0
    assert ex.overshoot(e, t, np.array([3.0])) == pytest.approx(0.5, abs=1e-15)
    assert ex.overshoot(np.array([1.0, 0.5, 0.0]), t[:3], np.array([])) == 0.0
    assert ex.overshoot(np.array([0.0, 0.4, -0.1]), t[:3], np.array([])) == 0.1
    assert np.isnan(ex.overshoot(np.array([1.0, np.nan]), t[:2], np.array([])))
    assert ex.excursion(e, t, np.array([3.0])).max() == pytest.approx(0.5, abs=1e-15)


def test_the_run_is_the_toml_example():
    tomllib = pytest.importorskip("tomllib")
    import numpy as np

    ex = load_example()
    c = tomllib.loads(CONFIG.read_text())
    assert c["duration"] == ex.DURATION and c["period"] == ex.PERIOD
    assert c["controller"]["alpha"] == ex.ALPHA
    tr = c["trajectory"]
    assert (tr["kind"], tr["space"], tr["interpolation"]) == ("waypoints", "joint", "hold")
    points = np.array(tr["points"])
    assert np.array_equal(points[:, 0], ex.TIMES)
    assert np.array_equal(points[:, 1:], ex.POINTS)
    assert c["initial"]["error"] == [ex.INITIAL_ERROR]
    assert c["initial"]["error_rate"] == [0.0]
    assert (CONFIG.parent / c["robot"]["urdf"]).resolve() == ex.URDF.resolve()
    assert "limits" not in c


def test_a_run_too_short_for_the_reversal_is_a_usage_error():
    p = run_example("--duration", "1.0")
    assert p.returncode == 2, p.stderr
    assert "--duration" in p.stderr
