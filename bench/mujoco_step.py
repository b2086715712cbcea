#!/usr/bin/env python3
"""The cost of one simulated control period: oaca against MuJoCo's mj_step, same URDFs.

    bench/mujoco_step.py [URDF ...] [--oaca PATH] [--steps 20000] [--rounds 5]
                         [--repeats 2] [--json FILE]

Default URDFs: the UR5 and the Panda of crates/dynamics/tests/urdf. For each URDF, back
to back, --repeats times: `oaca bench control --urdf FILE` and `... --limits` (its LAST
stdout line is {"controller_us":..,"plant_us":..,"period_us":..,"substeps":..}: OACA's
computed-torque update plus the plant at its default RK4 substeps, h = 1 ms), then
MuJoCo's mj_step at timestep 1 ms with the Euler and the RK4 integrator (mujoco pinned by
bench/mujoco_env.sh). This script keeps the minimum over the repeats of each.

MuJoCo's model is the same URDF, loaded by MuJoCo's own URDF compiler with every
<visual> and <collision> removed (no geometry, so no contacts), contacts, joint limits and
equality constraints (the Panda's mimic finger) disabled, and joint damping and friction
set to 0: what oaca's plant integrates (rigid bodies, the fingers as independent joints).
MuJoCo steps from a fixed state with no applied force, 1000 steps per call (mj_step's
nstep, so no Python per step; then the state is reset), `--steps` steps per round,
median of --rounds rounds.

Goals (docs/dynamics.md): oaca's whole period <= MuJoCo's Euler step, and MuJoCo's RK4
step >= 3x oaca's period. Exit status 0 (a missed goal is reported, not fatal); 2 on a
usage or environment error.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import pathlib
import statistics
import subprocess
import sys
import time

REPO_ROOT = pathlib.Path(__file__).resolve().parent.parent
DEFAULT_URDFS = ["crates/dynamics/tests/urdf/ur5_robot.urdf",
                 "crates/dynamics/tests/urdf/panda.urdf"]
KEYS = ["controller_us", "plant_us", "period_us", "substeps"]
TIMESTEP = 1e-3
CHUNK = 1000


def log(msg: str) -> None:
    print(f"mujoco_step: {msg}", file=sys.stderr, flush=True)


def die(msg: str, code: int = 2):
    log(f"error: {msg}")
    sys.exit(code)


def ensure_mujoco():
    """Imports mujoco, re-running this script with bench/mujoco_env.sh's venv if needed."""
    try:
        import mujoco  # noqa: F401
        return mujoco
    except ImportError:
        pass
    if os.environ.get("OACA_MUJOCO_REEXEC"):
        die("mujoco is not importable even in the venv")
    out = subprocess.run([str(REPO_ROOT / "bench/mujoco_env.sh")], capture_output=True,
                         text=True, stdin=subprocess.DEVNULL)
    if out.returncode != 0:
        die(f"bench/mujoco_env.sh failed:\n{out.stderr}")
    py = pathlib.Path(out.stdout.strip().splitlines()[-1]) / "bin" / "python"
    os.environ["OACA_MUJOCO_REEXEC"] = "1"
    os.execv(str(py), [str(py), __file__, *sys.argv[1:]])


def urdf_without_geometry(urdf: pathlib.Path) -> str:
    """The URDF as examples/python/mujoco_ur5.py gives it to MuJoCo (its top level imports
    numpy only, which mujoco brings)."""
    path = REPO_ROOT / "examples" / "python" / "mujoco_ur5.py"
    spec = importlib.util.spec_from_file_location("mujoco_ur5", path)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    return example.urdf_without_geometry(urdf)


def mujoco_model(mujoco, urdf: pathlib.Path):
    m = mujoco.MjModel.from_xml_string(urdf_without_geometry(urdf))
    m.opt.timestep = TIMESTEP
    off = mujoco.mjtDisableBit
    m.opt.disableflags |= off.mjDSBL_CONTACT | off.mjDSBL_LIMIT | off.mjDSBL_EQUALITY
    m.dof_damping[:] = 0.0
    m.dof_frictionloss[:] = 0.0
    return m


def time_mujoco(mujoco, m, integrator, steps: int, rounds: int) -> float:
    """Microseconds per mj_step, median of rounds, each from the same state."""
    m.opt.integrator = integrator
    d = mujoco.MjData(m)
    lo, hi = m.jnt_range[:, 0], m.jnt_range[:, 1]
    q0 = [(a + b) / 2 if a < b else 0.0 for a, b in zip(lo, hi)]
    samples = []
    for r in range(rounds + 1):  # the first is a warm-up
        n = steps if r else max(1, steps // 10)
        elapsed, done = 0.0, 0
        while done < n:
            # Free motion from the same state for at most CHUNK steps (a second of it),
            # before the unactuated arm swings fast enough to change what a step costs.
            mujoco.mj_resetData(m, d)
            d.qpos[:] = q0
            d.qvel[:] = 0.5
            k = min(CHUNK, n - done)
            t = time.perf_counter()
            mujoco.mj_step(m, d, nstep=k)
            elapsed += time.perf_counter() - t
            done += k
            if d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number:
                die("MuJoCo's simulation went unstable")
        if r:
            samples.append(elapsed * 1e6 / n)
    return statistics.median(samples)


def ours(oaca: pathlib.Path, urdf: pathlib.Path, limits: bool) -> dict:
    cmd = [str(oaca), "bench", "control", "--urdf", str(urdf)] + (["--limits"] if limits else [])
    p = subprocess.run(cmd, capture_output=True, text=True, stdin=subprocess.DEVNULL)
    if p.returncode != 0:
        die(f"{' '.join(cmd)} failed:\n{p.stderr}")
    lines = [ln for ln in p.stdout.strip().splitlines() if ln.strip()]
    try:
        d = json.loads(lines[-1])
    except (IndexError, json.JSONDecodeError) as e:
        die(f"{' '.join(cmd)}: the last line is not JSON ({e})")
    if sorted(d) != sorted(KEYS):
        die(f"{' '.join(cmd)}: JSON keys {sorted(d)}, expected {KEYS}")
    return d


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("urdfs", nargs="*", help="URDF files (default: UR5 and Panda)")
    ap.add_argument("--oaca", default="target/release/oaca", help="oaca binary")
    ap.add_argument("--steps", type=int, default=20000, help="mj_step calls per round")
    ap.add_argument("--rounds", type=int, default=5, help="rounds (median)")
    ap.add_argument("--repeats", type=int, default=2, help="alternations ours/MuJoCo (min)")
    ap.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    args = ap.parse_args()
    if args.steps < 1 or args.rounds < 1 or args.repeats < 1:
        die("--steps, --rounds and --repeats must be positive")
    mujoco = ensure_mujoco()
    oaca = pathlib.Path(args.oaca)
    if not oaca.is_absolute():
        oaca = REPO_ROOT / oaca
    if not oaca.exists():
        die(f"oaca binary not found at {oaca} (cargo build --release -p oaca-cli)")
    urdfs = [pathlib.Path(u) for u in (args.urdfs or [REPO_ROOT / u for u in DEFAULT_URDFS])]
    integrators = {"euler": mujoco.mjtIntegrator.mjINT_EULER,
                   "rk4": mujoco.mjtIntegrator.mjINT_RK4}
    results = []
    for urdf in urdfs:
        if not urdf.exists():
            die(f"{urdf}: no such file")
        m = mujoco_model(mujoco, urdf)
        best: dict[str, dict] = {}
        for _ in range(args.repeats):
            runs = {"ours": ours(oaca, urdf, False), "ours_limits": ours(oaca, urdf, True)}
            for name, integ in integrators.items():
                runs[name] = {"step_us": time_mujoco(mujoco, m, integ, args.steps, args.rounds)}
            for name, r in runs.items():
                b = best.setdefault(name, dict(r))
                for k, v in r.items():
                    if k.endswith("_us"):
                        b[k] = min(b[k], v)
        results.append({"urdf": str(urdf), "nv": m.nv, **best})

    print(f"MuJoCo {mujoco.__version__}: mj_step, timestep {TIMESTEP * 1e3:g} ms, no contacts, "
          f"limits or equalities, {args.steps} steps x {args.rounds} rounds (median); "
          f"min of {args.repeats} repeats")
    print("oaca: `oaca bench control` (OACA alpha = 40, h = 1 ms, the plant at its default "
          "substeps); limits = the URDF's, kept by the controller")
    head = (f"{'robot':<16} {'nv':>3} {'limits':>6} {'ctrl us':>8} {'plant us':>9} "
            f"{'period us':>9} {'sub':>3} {'Euler us':>8} {'RK4 us':>8} "
            f"{'ours/Euler':>10} {'RK4/ours':>8}  goals (<= 1, >= 3)")
    print(head)
    for r in results:
        eu, rk = r["euler"]["step_us"], r["rk4"]["step_us"]
        for key, lim in (("ours", "no"), ("ours_limits", "URDF")):
            o = r[key]
            p = o["period_us"]
            ok = "met" if p <= eu and rk / p >= 3 else "MISSED"
            print(f"{pathlib.Path(r['urdf']).stem:<16} {r['nv']:>3} {lim:>6} "
                  f"{o['controller_us']:>8.3f} {o['plant_us']:>9.3f} {p:>9.3f} "
                  f"{o['substeps']:>3} {eu:>8.3f} {rk:>8.3f} {p / eu:>10.2f} {rk / p:>8.2f}  {ok}")
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(
            {"mujoco": mujoco.__version__, "results": results}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
