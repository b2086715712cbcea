#!/usr/bin/env python3
"""The cost of oaca's Python calls against Pinocchio's, measured in one run.

    bench/python_speed.py [--states 10000] [--rounds 7] [--json FILE]

On the UR5 of crates/dynamics/tests/urdf, with Pinocchio and oaca in the running
interpreter (pip install ./python pin):
- one `Robot.rnea(q, v, a)` call against one `pinocchio.rnea(model, data, q, v, a)` call;
- one batched `Robot.rnea` over --states states, per state, against a Python loop of
  `pinocchio.rnea` over the same states (a batch runs on every core; it is also measured
  on one, in a child process bound to one CPU);
- one `Controller.update` (OACA keeping the URDF's limits, and PD), the cost of a 1 kHz
  loop's control step.

Each figure is the minimum over --rounds rounds of the mean of a timed block, so that a
busy machine shows as spread between rounds rather than as a slower minimum. Goals
(python/README.md): rnea per call no slower than Pinocchio's; the batch at least 5x
faster per state than the loop; Controller.update at most 5 us. A missed goal is
reported, and the exit status is still 0; 2 on an environment error.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import timeit

REPO = pathlib.Path(__file__).resolve().parent.parent
UR5 = REPO / "crates" / "dynamics" / "tests" / "urdf" / "ur5_robot.urdf"


def per_call(f, number: int, rounds: int) -> float:
    """Seconds per call of `f`: the fastest round's mean."""
    return min(timeit.repeat(f, number=number, repeat=rounds)) / number


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--states", type=int, default=10_000)
    p.add_argument("--rounds", type=int, default=7)
    p.add_argument("--json", type=pathlib.Path)
    p.add_argument("--batch-only", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.batch_only:
        # A batch spreads over the CPUs this process may run on: here, one.
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    try:
        import numpy as np
        import pinocchio as pin

        import oaca
    except ImportError as e:
        print(f"python_speed: {e} (pip install ./python pin)", file=sys.stderr)
        return 2

    robot = oaca.Robot.from_urdf(UR5)
    model = pin.buildModelFromUrdf(str(UR5))
    data = model.createData()
    rng = np.random.default_rng(0)
    q, v, a = rng.uniform(-1, 1, (3, args.states, model.nv))
    q0, v0, a0 = q[0].copy(), v[0].copy(), a[0].copy()
    calls = 20_000

    ours = per_call(lambda: robot.rnea(q0, v0, a0), calls, args.rounds)
    theirs = per_call(lambda: pin.rnea(model, data, q0, v0, a0), calls, args.rounds)

    def pin_loop():
        for k in range(args.states):
            pin.rnea(model, data, q[k], v[k], a[k])

    batch = per_call(lambda: robot.rnea(q, v, a), 10, args.rounds) / args.states
    if args.batch_only:
        print(json.dumps({"batch": batch}))
        return 0
    child = subprocess.run(
        [sys.executable, __file__, "--batch-only", "--states", str(args.states), "--rounds",
         str(args.rounds)], capture_output=True, text=True, check=True)
    batch_one = json.loads(child.stdout.strip().splitlines()[-1])["batch"]
    loop = per_call(pin_loop, 1, args.rounds) / args.states

    zero = np.zeros(model.nv)
    ref = np.array([0.6, -1.0, 1.2, -1.8, -1.57, 0.5])
    state = np.array([0.5, -1.05, 1.25, -1.85, -1.57, 0.45])
    rate = np.full(model.nv, 0.1)
    update = {}
    for kind in ("oaca", "pd"):
        ctl = oaca.Controller(robot, kind, alpha=30.0, period=1e-3)
        update[kind] = per_call(lambda: ctl.update(state, rate, ref, zero, zero), calls, args.rounds)

    us = 1e6
    rows = [
        ("Robot.rnea, one call", ours * us, f"pinocchio.rnea {theirs * us:.2f} us", theirs / ours,
         "ratio >= 1", theirs >= ours),
        (f"Robot.rnea, batch of {args.states}, per state", batch * us,
         f"loop of pinocchio.rnea {loop * us:.2f} us", loop / batch, "ratio >= 5", loop >= 5 * batch),
        ("  the same batch on one core", batch_one * us, f"loop of pinocchio.rnea {loop * us:.2f} us",
         loop / batch_one, "", True),
        ("Controller.update, OACA with the URDF limits", update["oaca"] * us, "", None, "<= 5 us",
         update["oaca"] <= 5e-6),
        ("Controller.update, PD", update["pd"] * us, "", None, "<= 5 us", update["pd"] <= 5e-6),
    ]
    print(f"oaca {oaca.__version__}, pinocchio {pin.__version__}, numpy {np.__version__}, "
          f"Python {sys.version.split()[0]}; UR5; minimum of {args.rounds} rounds")
    print(f"{'call':<50}{'us':>8}  {'against':<34}{'ratio':>7}  goal")
    for name, t, against, ratio, goal, met in rows:
        r = f"{ratio:.2f}" if ratio is not None else ""
        verdict = f"{goal}: {'met' if met else 'MISSED'}" if goal else ""
        print(f"{name:<50}{t:>8.2f}  {against:<34}{r:>7}  {verdict}")
    result = {
        "rnea_us": ours * us, "pinocchio_rnea_us": theirs * us,
        "batch_rnea_us_per_state": batch * us, "batch_rnea_one_core_us_per_state": batch_one * us,
        "pinocchio_loop_us_per_state": loop * us,
        "controller_update_oaca_us": update["oaca"] * us, "controller_update_pd_us": update["pd"] * us,
        "goals_met": all(row[-1] for row in rows),
    }
    print(json.dumps(result))
    if args.json:
        args.json.write_text(json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
