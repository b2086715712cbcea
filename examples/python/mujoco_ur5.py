#!/usr/bin/env python3
"""OACA and PD on a UR5 simulated by MuJoCo: the joint-step reversal, overshoot per joint.

    pip install ./python mujoco==4.0.1 matplotlib==3.11.2
    python examples/python/mujoco_ur5.py [--duration 5] [--figure PATH] [--json]

A client of the Python package `oaca`, with MuJoCo as the plant. The run is the one of
examples/ur5_joint_steps.toml: the UR5 of crates/dynamics/tests/urdf/ur5_robot.urdf in joint
space, period h = 1 ms, alpha = 30 1/s, held steps to the postures commanded at t = 0, 1.0,
1.1 and 3.0 s, starting at rest 0.1 rad short of the first posture on every joint. At
t = 1.1 s the target jumps back while the arm is still moving towards the posture of 1.0 s,
into the region where PD overshoots. The reference's velocity and acceleration are 0.

Every period the script reads MuJoCo's qpos/qvel, calls `oaca.Controller.update` (OACA, then
PD, each from the same start), writes the torque to `ctrl` and steps MuJoCo over the period
with the torque held. It prints the overshoot of each joint for both. The measure is the
project's (crates/lab/src/metrics.rs): per joint, the largest excursion past zero error,
opposite to the error each stretch of the reference started with, with stretches split at
the reference's jumps. Beside it the script prints the same run on our own simulator
(`oaca.run`). --figure saves a figure (matplotlib): each joint's error, and its excursion past
zero on a log scale against the bound. With --json the last stdout line is one JSON object
holding every number below. Exit status: 0 when PD overshoots beyond the bound and OACA stays
within it on every joint; 1 when not, or when the plant's floor exceeds the budget the bound
was derived for; 2 on a usage or environment error.

The plant
---------
MuJoCo loads the URDF with its own URDF compiler (`MjSpec.from_string`). Every <visual> and
<collision> is removed, and three compiler options are set:
- `inertiafromgeom="false"`: there is no geometry, so the URDF's <inertial> are the only
  masses.
- `balanceinertia="false"`: MuJoCo keeps the URDF's inertias as written.
- `fusestatic` is left at its default: links on fixed joints merge into their parents (the
  base links into the world, the massless ee_link and tool0 into wrist 3).
Contacts, joint limits and equality constraints are disabled. Joint damping, friction loss
and armature are 0, as in the URDF and in our model. Each joint gets one `motor` actuator,
gear 1, `ctrllimited`, whose `ctrlrange` is the URDF's effort limit (150, 150, 150, 28, 28,
28 N m). MuJoCo clips a torque beyond it, as our own simulator's plant does. (MuJoCo's URDF
import also sets each joint's `actuatorfrcrange` to the effort limit, the same clip again.)
OACA keeps the limits itself (`limits=None`: the URDF's torque, position and velocity
limits). PD is only clipped.

Integrator: MuJoCo's RK4 (`mjINT_RK4`) at a timestep of h/8 = 0.125 ms, 8 `mj_step` per
control period with `ctrl` held (a zero-order hold, as in our simulator).
- RK4, because our own plant uses it. MuJoCo's Euler (and implicitfast) at 1 ms is first
  order: along these runs it is 7.9e-5 rad and 3.0e-4 rad/s off our model per period.
- 8 substeps, so that the plant is more accurate than the model prediction it is compared
  with (4 RK4 steps of 0.25 ms, below). At 4 substeps MuJoCo's RK4 is our prediction's
  algorithm and the two agree to 2e-16.
Step doubling (8 against 16 steps per period) puts the plant's own integration error at
3.6e-15 rad and 3.1e-15 rad/s per period along the runs.

The floor, measured
-------------------
The floor is what the plant does that our model does not predict. From each state of both
runs, under the torque MuJoCo applied over that period (`actuator_force`), the script
compares MuJoCo's state one period later with our model's prediction: `robot.aba(q, v, tau)`
(forward dynamics) integrated by RK4 over the period, in 4 steps of 0.25 ms.

Over all 10,000 periods of the two 5 s runs, the largest difference was 1.8e-15 rad in
position and 5.0e-14 rad/s in velocity (`floor_q`, `floor_v` in the JSON).

MuJoCo's model is ours. At 12 states along the runs:
- its mass matrix (`mj_fullM`) differs from `robot.crba(q)` by at most 3.6e-15 (relative
  1.2e-15);
- its bias `qfrc_bias` differs from `robot.rnea(q, v, 0)` by at most 2.1e-14 N m;
- its gravity torque (the bias at rest) differs from `robot.gravity(q)` by at most
  1.8e-14 N m.
Armature, damping and friction loss are 0. Fusing the static links changes no moving body.
What is left is rounding, plus the truncation of our 0.25 ms RK4. MuJoCo's runs stay within
1.0e-11 rad and 1.7e-10 rad/s of our own simulator's over the 5 s, and the overshoots agree
to 3 significant digits.

The bound
---------
The example asserts this bound on the overshoot past the target, on every joint for OACA,
and requires PD to exceed it on some joint:

    bound = 1.5e-5 + 2 (4 FLOOR_Q / (alpha h) + FLOOR_V / (alpha^2 h)) = 1.50005e-5 rad

The terms:
- 1.5e-5 rad is OACA's crossing floor on an arm with an exact model (docs/guarantee.md §10,
  the bound `oaca verify arm` enforces, twice the worst measured; its relative term,
  1e-5 |e_s|, is below 7e-6 rad on these steps). With an exact model the law itself never
  crosses. The residual comes from the held torque: it is constant over a period while the
  dynamics change within it. MuJoCo integrates the same dynamics under the same held torque,
  so it leaves the same residual. On this run it is 9.0e-8 rad (wrist 1) on both plants.
- The plant's floor adds to it. A position miss of floor_q per period is a kick, and PD near
  the target balances a kick `4 kick / (alpha h)` away from zero (docs/guarantee.md §10). A
  velocity miss of floor_v per period is an unmodelled acceleration floor_v / h, which the
  critically damped law holds at an error of (floor_v / h) / alpha^2. The bound takes twice
  their sum, as the project doubles its measured floors.
- The sum is evaluated at the floor budget, FLOOR_Q = 1e-12 rad and FLOOR_V = 1e-10 rad/s.
  That is about 500 and 2000 times the measured floor, room for other platforms' rounding.
  The plant's share is then 4.9e-10 rad. At the measured floor it would be 5.9e-13 rad.
  If the floor measured in a run exceeds the budget, the example exits 1.
As a check of how conservative the bound is: with MuJoCo's Euler at 1 ms (floor 7.9e-5 rad,
3.0e-4 rad/s; not an option here) the formula gives 0.02 rad, while OACA's worst overshoot
was 9.1e-6 rad.

Result (mujoco 4.0.1, 5 s)
--------------------------
OACA's largest overshoot was 9.0e-8 rad (wrist 1; elbow 4.5e-8, the others 0). PD's was
0.0144 rad (shoulder pan; shoulder lift 0.0050, elbow 0.0103, wrist 1 0.0045, wrist 3 0.0118,
wrist 2 0), which exceeds the bound on 5 of the 6 joints. PD asks for up to 269 N m on the
shoulder pan joint and MuJoCo clips it to 150 N m. OACA's peak command is 126 N m. Each
run takes about 0.6 s, about 110 us per period, most of it MuJoCo's 8 RK4 steps (`update`
takes about 5 us). The whole script takes about 4 s with the figure.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time
import xml.etree.ElementTree as ET

import numpy as np

REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]
URDF = REPO_ROOT / "crates/dynamics/tests/urdf/ur5_robot.urdf"

# examples/ur5_joint_steps.toml (python/tests/test_mujoco_example.py checks they agree).
DURATION = 5.0
PERIOD = 1e-3
ALPHA = 30.0
TIMES = np.array([0.0, 1.0, 1.1, 3.0])
POINTS = np.array([
    [0.0, -1.2, 1.6, -1.97, -1.57, 0.0],
    [0.6, -1.0, 1.2, -1.80, -1.57, 0.5],
    [0.36, -1.08, 1.36, -1.868, -1.57, 0.3],
    [-0.3, -1.4, 1.9, -2.1, -1.3, -0.4],
])
INITIAL_ERROR = 0.1
# The reversal: PD overshoots after the jump at 1.1 s, so a run must go on past it.
MIN_DURATION = 1.3

PLANT_SUBSTEPS = 8  # MuJoCo RK4 steps per control period (0.125 ms)
MODEL_SUBSTEPS = 4  # our model's prediction: RK4 steps of robot.aba per period (0.25 ms)

# OACA's crossing floor on an arm with the exact model (rad), docs/guarantee.md §10.
EXACT_MODEL_FLOOR = 1.5e-5
# The plant floor the bound is derived for (rad and rad/s per period); measured 1.8e-15 and
# 5.0e-14. A larger measured floor fails the run: the bound would not cover it.
FLOOR_Q = 1e-12
FLOOR_V = 1e-10
SAFETY = 2.0


def plant_share(floor_q: float, floor_v: float) -> float:
    """What a plant floor per period adds to the crossing (rad): see the docstring."""
    h = PERIOD
    return SAFETY * (4.0 * floor_q / (ALPHA * h) + floor_v / (ALPHA**2 * h))


BOUND = EXACT_MODEL_FLOOR + plant_share(FLOOR_Q, FLOOR_V)


def log(msg: str) -> None:
    print(f"mujoco_ur5: {msg}", file=sys.stderr, flush=True)


class UsageError(Exception):
    pass


# ---------------------------------------------------------------------------------------
# The plant


def urdf_without_geometry(urdf: pathlib.Path, **compiler: str) -> str:
    """The URDF for MuJoCo's URDF compiler with every <visual> and <collision> removed, the
    inertias kept as written (`balanceinertia="false"`) and the further `compiler` options.
    bench/mujoco_step.py loads its URDFs with it too."""
    root = ET.parse(urdf).getroot()
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for e in link.findall(tag):
                link.remove(e)
    ext = ET.SubElement(root, "mujoco")
    ET.SubElement(ext, "compiler", discardvisual="true", balanceinertia="false", **compiler)
    return ET.tostring(root, encoding="unicode")


def mujoco_model(mujoco, urdf: pathlib.Path, robot):
    """MuJoCo's model of the URDF: no geometry, contacts, limits or equalities, a torque
    motor per joint clipped at the torque limit our controller keeps (the URDF's effort),
    RK4 at PERIOD / PLANT_SUBSTEPS."""
    spec = mujoco.MjSpec.from_string(urdf_without_geometry(urdf, inertiafromgeom="false"))
    names = [j.name for j in spec.joints]
    if names != robot.joint_names:
        raise UsageError(f"MuJoCo's joints {names} are not oaca's {robot.joint_names}")
    effort = dict(zip(names, robot.limits()["torque"]))
    for name in names:
        a = spec.add_actuator()
        a.name = name
        a.target = name
        a.trntype = mujoco.mjtTrn.mjTRN_JOINT
        a.gear[0] = 1.0  # a motor: force = ctrl, no dynamics, no bias
        if np.isfinite(effort[name]):
            a.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            a.ctrlrange = [-effort[name], effort[name]]
    m = spec.compile()
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    m.opt.timestep = PERIOD / PLANT_SUBSTEPS
    off = mujoco.mjtDisableBit
    m.opt.disableflags |= off.mjDSBL_CONTACT | off.mjDSBL_LIMIT | off.mjDSBL_EQUALITY
    m.dof_damping[:] = 0.0
    m.dof_frictionloss[:] = 0.0
    m.dof_armature[:] = 0.0
    return m


# ---------------------------------------------------------------------------------------
# The runs


def reference(t: np.ndarray) -> np.ndarray:
    """The held steps at times t: the last point whose time is at or before t."""
    return POINTS[np.maximum(np.searchsorted(TIMES, t, side="right") - 1, 0)]


def simulate(mujoco, m, oaca, robot, kind: str, duration: float) -> dict:
    """One run on MuJoCo, sampled every period (round(duration / h) + 1 samples)."""
    ctl = oaca.Controller(robot, kind=kind, alpha=ALPHA, period=PERIOD, space="joint")
    d = mujoco.MjData(m)
    n = int(round(duration / PERIOD)) + 1
    t = np.arange(n) * PERIOD
    ref = reference(t)
    nv = m.nv
    q, dq = np.empty((n, nv)), np.empty((n, nv))
    cmd, applied = np.empty((n, nv)), np.zeros((n, nv))
    laws = []
    d.qpos[:] = ref[0] - INITIAL_ERROR
    d.qvel[:] = 0.0
    zero = np.zeros(nv)
    start = time.perf_counter()
    for k in range(n):
        q[k] = d.qpos
        dq[k] = d.qvel
        tau, law = ctl.update(q[k], dq[k], ref[k], zero, zero)
        cmd[k] = tau
        laws.append(law)
        if k + 1 == n:
            break
        d.ctrl[:] = tau
        mujoco.mj_step(m, d, nstep=PLANT_SUBSTEPS)
        applied[k] = d.actuator_force  # the torque MuJoCo held over the period, clipped
        if d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number:
            raise RuntimeError(f"{kind}: MuJoCo's simulation went unstable at t = {t[k]:g} s")
    elapsed = time.perf_counter() - start
    return {"kind": kind, "t": t, "ref": ref, "q": q, "dq": dq, "cmd": cmd,
            "tau": applied, "laws": laws, "seconds": elapsed}


# ---------------------------------------------------------------------------------------
# Metrics: crates/lab/src/metrics.rs


def stretches(t: np.ndarray, jumps: np.ndarray):
    """Index ranges between reference jumps, each to the first sample at or after the next
    jump (metrics.rs `stretches`)."""
    start = 0
    while start < len(t):
        later = jumps[jumps > t[start]]
        end = int(np.searchsorted(t, later[0], side="left")) if len(later) else len(t)
        end = max(end, start + 1)
        yield start, end
        start = end


def overshoot(errors: np.ndarray, t: np.ndarray, jumps: np.ndarray) -> float:
    """Largest excursion past zero against the sign each stretch started with: the sign of
    its first error clear of zero (metrics.rs `overshoot`). NaN if any error is NaN."""
    if np.isnan(errors).any():
        return float("nan")
    clear = 1e-9 * np.abs(errors).max(initial=0.0)
    worst = 0.0
    for a, b in stretches(t, jumps):
        stretch = errors[a:b]
        off = np.flatnonzero(np.abs(stretch) > clear)
        if len(off):
            sign = np.sign(stretch[off[0]])
            worst = max(worst, float((-sign * stretch[off[0]:]).max()))
    return worst


def excursion(errors: np.ndarray, t: np.ndarray, jumps: np.ndarray) -> np.ndarray:
    """Per sample, how far past zero the error is against its stretch's sign (>= 0): the
    curve whose maximum is `overshoot`."""
    out = np.zeros_like(errors)
    clear = 1e-9 * np.abs(errors).max(initial=0.0)
    for a, b in stretches(t, jumps):
        stretch = errors[a:b]
        off = np.flatnonzero(np.abs(stretch) > clear)
        if len(off):
            f = a + off[0]
            out[f:b] = np.maximum(-np.sign(stretch[off[0]]) * errors[f:b], 0.0)
    return out


def overshoots(run: dict) -> list[float]:
    e = run["ref"] - run["q"]
    return [overshoot(e[:, j], run["t"], TIMES[1:]) for j in range(e.shape[1])]


# ---------------------------------------------------------------------------------------
# The floor: MuJoCo's period against our model's prediction


def predict(robot, q, v, tau, period: float, substeps: int):
    """Our model's states one period on: classical RK4 of robot.aba, tau held, over a
    batch of states (N, nv) at once."""
    dt = period / substeps
    q, v = q.copy(), v.copy()
    for _ in range(substeps):
        k1q, k1v = v, robot.aba(q, v, tau)
        k2q = v + 0.5 * dt * k1v
        k2v = robot.aba(q + 0.5 * dt * k1q, k2q, tau)
        k3q = v + 0.5 * dt * k2v
        k3v = robot.aba(q + 0.5 * dt * k2q, k3q, tau)
        k4q = v + dt * k3v
        k4v = robot.aba(q + dt * k3q, k4q, tau)
        q = q + dt / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q)
        v = v + dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
    return q, v


def floor(robot, runs: list[dict]) -> dict:
    """The largest one-period difference, over every period of the runs, between MuJoCo's
    next state and our model's prediction from the same state under the same torque."""
    q0 = np.concatenate([r["q"][:-1] for r in runs])
    v0 = np.concatenate([r["dq"][:-1] for r in runs])
    tau = np.concatenate([r["tau"][:-1] for r in runs])
    q1 = np.concatenate([r["q"][1:] for r in runs])
    v1 = np.concatenate([r["dq"][1:] for r in runs])
    start = time.perf_counter()
    qp, vp = predict(robot, q0, v0, tau, PERIOD, MODEL_SUBSTEPS)
    dq_, dv_ = np.abs(qp - q1), np.abs(vp - v1)
    return {"floor_q": float(dq_.max()), "floor_v": float(dv_.max()),
            "floor_q_joint": dq_.max(axis=0).tolist(), "floor_v_joint": dv_.max(axis=0).tolist(),
            "periods": len(q0), "seconds": time.perf_counter() - start}


def plant_accuracy(mujoco, m, runs: list[dict], every: int) -> dict:
    """MuJoCo's own integration error per period, by step doubling: PLANT_SUBSTEPS RK4 steps
    against twice as many of half the timestep, from states along the runs."""
    d = mujoco.MjData(m)
    timestep = m.opt.timestep
    worst_q = worst_v = 0.0
    try:
        for r in runs:
            for k in range(0, len(r["t"]) - 1, every):
                ends = []
                for steps in (PLANT_SUBSTEPS, 2 * PLANT_SUBSTEPS):
                    mujoco.mj_resetData(m, d)
                    d.qpos[:], d.qvel[:], d.ctrl[:] = r["q"][k], r["dq"][k], r["cmd"][k]
                    m.opt.timestep = PERIOD / steps
                    mujoco.mj_step(m, d, nstep=steps)
                    ends.append((d.qpos.copy(), d.qvel.copy()))
                (qa, va), (qb, vb) = ends
                worst_q = max(worst_q, float(np.abs(qa - qb).max()))
                worst_v = max(worst_v, float(np.abs(va - vb).max()))
    finally:
        m.opt.timestep = timestep
    return {"plant_error_q": worst_q, "plant_error_v": worst_v}


def model_difference(mujoco, m, robot, runs: list[dict], postures: int) -> dict:
    """MuJoCo's mass matrix, bias and gravity torque against robot.crba, robot.rnea(q, v, 0)
    and robot.gravity at states spread along the runs."""
    d = mujoco.MjData(m)
    full = np.zeros((m.nv, m.nv))
    mass = mass_rel = bias = grav = 0.0
    for r in runs:
        for k in np.linspace(0, len(r["t"]) - 1, postures, dtype=int):
            q, v = r["q"][k], r["dq"][k]
            d.qpos[:], d.qvel[:] = q, v
            mujoco.mj_forward(m, d)
            mujoco.mj_fullM(m, d, full)
            ours = np.asarray(robot.crba(q))
            mass = max(mass, float(np.abs(full - ours).max()))
            mass_rel = max(mass_rel, float(np.abs(full - ours).max() / np.abs(ours).max()))
            bias = max(bias, float(np.abs(d.qfrc_bias - robot.rnea(q, v, np.zeros(m.nv))).max()))
            d.qvel[:] = 0.0
            mujoco.mj_forward(m, d)
            grav = max(grav, float(np.abs(d.qfrc_bias - robot.gravity(q)).max()))
    return {"mass_matrix": mass, "mass_matrix_relative": mass_rel, "bias": bias,
            "gravity": grav, "postures": postures * len(runs),
            "armature": float(np.abs(m.dof_armature).max()),
            "damping": float(np.abs(m.dof_damping).max()),
            "frictionloss": float(np.abs(m.dof_frictionloss).max())}


def own_simulator(oaca, kind: str, duration: float, run: dict) -> dict:
    """The same run on our own simulator (`oaca.run`, the plant `oaca run` integrates: RK4,
    one step per period by default) against MuJoCo's: overshoots, and how far apart."""
    config = {
        "name": f"ur5-joint-steps-{kind}", "duration": duration, "period": PERIOD,
        "robot": {"urdf": str(URDF)}, "controller": {"kind": kind, "alpha": ALPHA},
        "trajectory": {"kind": "waypoints", "space": "joint", "interpolation": "hold",
                       "points": [[t, *p] for t, p in zip(TIMES.tolist(), POINTS.tolist())]},
        "initial": {"error": [INITIAL_ERROR], "error_rate": [0.0]},
    }
    series, summary = oaca.run(config)
    n = min(len(series["t"]), len(run["t"]))
    return {"overshoot": [float(o) for o in summary["overshoot_joint"]],
            "q_difference": float(np.abs(series["q"][:n] - run["q"][:n]).max()),
            "dq_difference": float(np.abs(series["dq"][:n] - run["dq"][:n]).max()),
            "samples": len(series["t"])}


# ---------------------------------------------------------------------------------------
# The figure


def figure(runs: list[dict], names: list[str], bound: float, path: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {"oaca": "tab:blue", "pd": "tab:red"}
    n = len(names)
    fig, axes = plt.subplots(n, 2, figsize=(11, 2.0 * n), sharex=True, squeeze=False)
    for j, name in enumerate(names):
        left, right = axes[j]
        for r in runs:
            e = r["ref"][:, j] - r["q"][:, j]
            left.plot(r["t"], e, color=colours.get(r["kind"]), lw=0.9, label=r["kind"].upper())
            past = excursion(e, r["t"], TIMES[1:])
            right.semilogy(r["t"], np.where(past > 0, past, np.nan), color=colours.get(r["kind"]),
                           lw=0.9, label=r["kind"].upper())
        right.axhline(bound, color="k", ls="--", lw=0.8, label=f"bound {bound:.2g} rad")
        worst = ", ".join(f"{r['kind'].upper()} {overshoots(r)[j]:.2g}" for r in runs)
        right.text(0.01, 0.95, f"overshoot (rad): {worst}", transform=right.transAxes,
                   ha="left", va="top", fontsize=7)
        right.set_ylim(1e-12, 1.0)
        right.set_yticks([1e-12, 1e-9, 1e-6, 1e-3, 1.0])
        right.minorticks_off()
        for ax in (left, right):
            for jump in TIMES[1:]:
                ax.axvline(jump, color="0.8", lw=0.6, zorder=0)
        left.set_ylabel(f"{name}\nerror (rad)", fontsize=8)
        right.set_ylabel("past zero (rad)", fontsize=8)
    axes[0][0].set_title("joint error r - q")
    axes[0][1].set_title("excursion past zero error (overshoot)")
    axes[0][0].legend(fontsize=8, loc="upper right")
    axes[0][1].legend(fontsize=8, loc="upper right")
    axes[-1][0].set_xlabel("t (s)")
    axes[-1][1].set_xlabel("t (s)")
    fig.suptitle("UR5 on MuJoCo: joint steps reversed at t = 1.1 s, alpha = 30 1/s, h = 1 ms")
    fig.subplots_adjust(left=0.1, right=0.98, bottom=0.05, top=0.93, wspace=0.25, hspace=0.15)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------------------------


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=DURATION,
                    help=f"simulated time (s), at least {MIN_DURATION} (default {DURATION})")
    ap.add_argument("--figure", metavar="PATH", help="save the figure there (PNG, matplotlib)")
    ap.add_argument("--json", action="store_true",
                    help="print every result as one JSON object on the last stdout line")
    ap.add_argument("--postures", type=int, default=6,
                    help="states per run at which the models are compared (default 6)")
    ap.add_argument("--accuracy-every", type=int, default=50,
                    help="step-double MuJoCo's period at every N-th state (default 50)")
    args = ap.parse_args(argv)
    try:
        if not (np.isfinite(args.duration) and args.duration >= MIN_DURATION):
            raise UsageError(f"--duration must be at least {MIN_DURATION} s (the reversal is at "
                             f"1.1 s), got {args.duration}")
        if args.postures < 1 or args.accuracy_every < 1:
            raise UsageError("--postures and --accuracy-every must be positive")
        try:
            import mujoco
        except ImportError:
            raise UsageError("mujoco is not installed: pip install mujoco==4.0.1") from None
        try:
            import oaca
        except ImportError:
            raise UsageError("oaca is not installed: pip install ./python") from None
        if args.figure:
            try:
                import matplotlib  # noqa: F401
            except ImportError:
                raise UsageError("--figure needs matplotlib: pip install matplotlib") from None
        if not URDF.exists():
            raise UsageError(f"{URDF}: no such file (run the example from the repository)")
        robot = oaca.Robot.from_urdf(str(URDF), gravity=(0.0, 0.0, -9.81))
        m = mujoco_model(mujoco, URDF, robot)
    except UsageError as e:
        log(f"error: {e}")
        return 2

    names = list(robot.joint_names)
    runs = [simulate(mujoco, m, oaca, robot, kind, args.duration) for kind in ("oaca", "pd")]
    fl = floor(robot, runs)
    acc = plant_accuracy(mujoco, m, runs, args.accuracy_every)
    diff = model_difference(mujoco, m, robot, runs, args.postures)
    result = {kind: overshoots(r) for kind, r in zip(("oaca", "pd"), runs)}
    own = {r["kind"]: own_simulator(oaca, r["kind"], args.duration, r) for r in runs}

    within_budget = fl["floor_q"] <= FLOOR_Q and fl["floor_v"] <= FLOOR_V
    oaca_ok = all(o <= BOUND for o in result["oaca"])
    pd_over = max(result["pd"]) > BOUND
    ok = within_budget and oaca_ok and pd_over

    print(f"UR5 on MuJoCo {mujoco.__version__} (RK4, {PLANT_SUBSTEPS} x "
          f"{PERIOD / PLANT_SUBSTEPS * 1e3:g} ms per {PERIOD * 1e3:g} ms period), "
          f"alpha = {ALPHA:g} 1/s, {args.duration:g} s")
    print(f"plant floor over {fl['periods']} periods: {fl['floor_q']:.2g} rad, "
          f"{fl['floor_v']:.2g} rad/s (budget {FLOOR_Q:g}, {FLOOR_V:g}); MuJoCo's own step "
          f"error {acc['plant_error_q']:.2g} rad, {acc['plant_error_v']:.2g} rad/s")
    print(f"models at {diff['postures']} states: mass matrix {diff['mass_matrix']:.2g} "
          f"(relative {diff['mass_matrix_relative']:.2g}), bias {diff['bias']:.2g} N m, "
          f"gravity {diff['gravity']:.2g} N m; armature {diff['armature']:g}")
    print(f"overshoot (rad), bound {BOUND:.6g}; (own): the same run on our own simulator, oaca.run")
    print(f"  {'joint':<22}{'OACA':>12}{'(own)':>12}{'PD':>12}{'(own)':>12}")
    rows = [(name, [result[k][j] for k in ("oaca", "pd")],
             [own[k]["overshoot"][j] for k in ("oaca", "pd")]) for j, name in enumerate(names)]
    rows.append(("max", [max(result[k]) for k in ("oaca", "pd")],
                 [max(own[k]["overshoot"]) for k in ("oaca", "pd")]))
    for name, (o, p), (oo, op) in rows:
        print(f"  {name:<22}{o:>12.3g}{oo:>12.3g}{p:>12.3g}{op:>12.3g}")
    print("MuJoCo's runs against our simulator's: "
          + ", ".join(f"{k.upper()} {v['q_difference']:.2g} rad, {v['dq_difference']:.2g} rad/s"
                      for k, v in own.items()))
    if not within_budget:
        print("FAIL: the plant floor exceeds the budget the bound was derived for")
    if not oaca_ok:
        bad = [n for n, o in zip(names, result["oaca"]) if o > BOUND]
        print(f"FAIL: OACA overshoots beyond {BOUND:.3g} rad on {', '.join(bad)}")
    if not pd_over:
        print(f"FAIL: PD does not overshoot beyond {BOUND:.3g} rad")
    if ok:
        print("ok: PD overshoots, OACA does not beyond the bound")
    if args.figure:
        figure(runs, names, BOUND, pathlib.Path(args.figure))
        print(f"figure: {args.figure}")
    if args.json:
        law_share = {}
        for r in runs:
            laws = np.array(r["laws"])
            law_share[r["kind"]] = {law: float((laws == law).mean()) for law in np.unique(laws)}
        print(json.dumps({
            "ok": ok, "mujoco": mujoco.__version__, "duration": args.duration,
            "period": PERIOD, "alpha": ALPHA, "plant_substeps": PLANT_SUBSTEPS,
            "model_substeps": MODEL_SUBSTEPS, "joints": names, "bound": BOUND,
            "overshoot": result, **fl, "floor_budget": [FLOOR_Q, FLOOR_V], **acc,
            "model_difference": diff, "own_simulator": own, "law_share": law_share,
            "peak_command": {r["kind"]: np.abs(r["cmd"]).max(axis=0).tolist() for r in runs},
            "run_seconds": {r["kind"]: r["seconds"] for r in runs},
        }))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
