#!/usr/bin/env python3
"""Validate `oaca dynamics` against Pinocchio on example-robot-data URDFs.

For each robot, N random states (q, v, a, tau) are drawn with a fixed seed and
sent to `oaca dynamics --urdf FILE --batch BATCHFILE` (one JSON object per line
in, one JSON object per line out). Each answer is compared with Pinocchio:

    tau            <- pin.rnea(model, data, q, v, a)
    mass_matrix    <- pin.crba(model, data, q), upper triangle mirrored to lower
    gravity_torque <- pin.computeGeneralizedGravity(model, data, q)
    bias           <- pin.nonLinearEffects(model, data, q, v)  (Coriolis + gravity)
    qdd            <- pin.aba(model, data, q, v, tau)

Error metric, per quantity, over all samples s and all elements i (for the
mass matrix, all entries (i, j)):

    err = max_{s,i} |ours[s][i] - pin[s][i]| / max(1, |pin[s][i]|)

i.e. absolute error where |pin| <= 1 and relative error above. Every quantity
must satisfy err <= --tol (default 1e-9). The joint names reported by oaca
must equal Pinocchio's model.names[1:] (depth-first order from the root).

Sampling (fixed --seed, default 0; per robot, numpy default_rng(seed + crc32(name))):
    q   ~ U[lower, upper] joint position limits; a limit that is non-finite is
          clipped to +-pi, and a degenerate range (upper <= lower, e.g. the
          double pendulum's URDF says lower=upper=0) is replaced by [-pi, pi]
    v   ~ U[-2, 2]    (rad/s or m/s)
    a   ~ U[-5, 5]    (rad/s^2 or m/s^2)
    tau ~ U[-10, 10]  (N m or N)
Gravity is Pinocchio's default (0, 0, -9.81), which is also oaca's default.

Exit status: 0 all robots pass, 1 a mismatch, 2 usage / environment error
(oaca binary missing or without `dynamics --urdf`, Pinocchio not importable,
URDF not found, malformed oaca output).

Usage:
    scripts/validate_pinocchio.py [--oaca target/release/oaca] [-n 200]
        [--seed 0] [--tol 1e-9] [--robot ur5 --robot panda ...] [--urdf FILE ...]
        [--keep DIR] [--report FILE.json]

If Pinocchio is not importable by the running interpreter, the script re-runs
itself with the repo's venv (${OACA_VENV:-<repo>/.venv}, made by
scripts/pinocchio_env.sh) when that exists.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import zlib

REPO_ROOT = pathlib.Path(__file__).resolve().parent.parent

ROBOTS = {
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "panda": "panda_description/urdf/panda.urdf",
    "double_pendulum_simple": "double_pendulum_description/urdf/double_pendulum_simple.urdf",
}
QUANTITIES = ["tau", "mass_matrix", "gravity_torque", "bias", "qdd"]


def die(msg: str, code: int = 2) -> "None":
    print(f"validate_pinocchio: error: {msg}", file=sys.stderr)
    sys.exit(code)


def venv_dir() -> pathlib.Path:
    v = pathlib.Path(os.environ.get("OACA_VENV", ".venv"))
    return v if v.is_absolute() else REPO_ROOT / v


def import_pinocchio():
    try:
        import numpy  # noqa: F401
        import pinocchio  # noqa: F401
        return
    except ImportError:
        pass
    py = venv_dir() / "bin" / "python"
    if py.exists() and os.environ.get("OACA_VALIDATE_REEXEC") != "1":
        os.environ["OACA_VALIDATE_REEXEC"] = "1"
        os.execv(str(py), [str(py), os.path.abspath(__file__), *sys.argv[1:]])
    die(
        "cannot import pinocchio/numpy; run scripts/pinocchio_env.sh and use "
        f"{py} (or set OACA_VENV)"
    )


def robots_dir() -> pathlib.Path:
    """<site-packages>/cmeel.prefix/share/example-robot-data/robots."""
    cands = []
    try:
        import example_robot_data  # older releases ship a python module

        cands.append(pathlib.Path(example_robot_data.__file__).resolve().parent.parent)
    except ImportError:
        pass
    for mod in ("cmeel", "pinocchio"):
        try:
            m = __import__(mod)
        except ImportError:
            continue
        p = pathlib.Path(m.__file__).resolve()
        cands.extend(p.parents)
    for base in cands:
        for sub in ("cmeel.prefix/share/example-robot-data/robots",
                    "share/example-robot-data/robots"):
            d = base / sub
            if (d / "ur_description").is_dir():
                return d
    die("example-robot-data robots not found (pip install example-robot-data; "
        "see scripts/pinocchio_env.sh)")


def sample_states(model, n: int, seed: int):
    import numpy as np

    rng = np.random.default_rng(seed)
    lo = np.array(model.lowerPositionLimit, dtype=float)
    hi = np.array(model.upperPositionLimit, dtype=float)
    lo = np.where(np.isfinite(lo), lo, -math.pi)
    hi = np.where(np.isfinite(hi), hi, math.pi)
    bad = hi <= lo
    lo = np.where(bad, -math.pi, lo)
    hi = np.where(bad, math.pi, hi)
    if model.nq != model.nv:
        die(f"model has nq={model.nq} != nv={model.nv} (continuous/free joints); "
            "not supported by this script")
    states = []
    for _ in range(n):
        states.append({
            "q": rng.uniform(lo, hi),
            "v": rng.uniform(-2.0, 2.0, model.nv),
            "a": rng.uniform(-5.0, 5.0, model.nv),
            "tau": rng.uniform(-10.0, 10.0, model.nv),
        })
    return states


def pinocchio_reference(model, states):
    import numpy as np
    import pinocchio as pin

    data = model.createData()
    out = []
    for s in states:
        q, v, a, tau = s["q"], s["v"], s["a"], s["tau"]
        r = {}
        r["tau"] = np.array(pin.rnea(model, data, q, v, a))
        M = np.array(pin.crba(model, data, q))
        M = np.triu(M) + np.triu(M, 1).T
        r["mass_matrix"] = M
        r["gravity_torque"] = np.array(pin.computeGeneralizedGravity(model, data, q))
        r["bias"] = np.array(pin.nonLinearEffects(model, data, q, v))
        r["qdd"] = np.array(pin.aba(model, data, q, v, tau))
        out.append(r)
    return out


def check_oaca(oaca: pathlib.Path) -> None:
    if not oaca.exists():
        die(f"oaca binary not found at {oaca} (build it: cargo build --release -p oaca-cli, "
            "or pass --oaca PATH)")
    if not os.access(oaca, os.X_OK):
        die(f"{oaca} is not executable")
    try:
        p = subprocess.run([str(oaca), "dynamics", "--help"], capture_output=True,
                           text=True, timeout=60, stdin=subprocess.DEVNULL)
    except OSError as e:
        die(f"cannot run {oaca}: {e}")
    if p.returncode != 0:
        msg = (p.stderr or p.stdout).strip().splitlines()
        die(f"{oaca} does not support `dynamics` (`dynamics --help` exit {p.returncode}: "
            f"{msg[0] if msg else 'no output'})")
    if "--urdf" not in p.stdout + p.stderr:
        die(f"{oaca} does not support `dynamics --urdf` yet (`oaca dynamics --help` "
            "does not mention --urdf)")


def run_oaca(oaca, urdf, states, keep_dir, name):
    tmpdir = tempfile.mkdtemp(prefix="oaca-validate-")
    try:
        batch = pathlib.Path(tmpdir) / f"{name}.jsonl"
        with open(batch, "w") as f:
            for s in states:
                f.write(json.dumps({k: [float(x) for x in s[k]]
                                    for k in ("q", "v", "a", "tau")}) + "\n")
        if keep_dir:
            pathlib.Path(keep_dir).mkdir(parents=True, exist_ok=True)
            shutil.copy(batch, pathlib.Path(keep_dir) / batch.name)
        cmd = [str(oaca), "dynamics", "--urdf", str(urdf), "--batch", str(batch)]
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=600,
                           stdin=subprocess.DEVNULL)
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)
    if p.returncode != 0:
        die(f"`{' '.join(cmd)}` failed with exit {p.returncode}:\n{p.stderr.strip()}")
    if keep_dir:
        (pathlib.Path(keep_dir) / f"{name}.oaca.jsonl").write_text(p.stdout)
    answers = []
    for ln, line in enumerate(p.stdout.splitlines(), 1):
        line = line.strip()
        if not line.startswith("{"):
            continue
        try:
            answers.append(json.loads(line))
        except json.JSONDecodeError as e:
            die(f"{name}: oaca stdout line {ln} is not valid JSON: {e}")
    if len(answers) != len(states):
        die(f"{name}: oaca printed {len(answers)} JSON objects for {len(states)} states")
    return answers


def compare(name, model, states, ref, answers):
    import numpy as np

    want_names = list(model.names[1:])
    nv = model.nv
    errs = {k: 0.0 for k in QUANTITIES}
    where = {k: None for k in QUANTITIES}
    problems = []
    for si, (r, a) in enumerate(zip(ref, answers)):
        missing = [k for k in ["joints", *QUANTITIES] if k not in a]
        if missing:
            die(f"{name}: oaca answer #{si} lacks key(s) {missing}")
        if list(a["joints"]) != want_names:
            problems.append(f"joint names/order differ: oaca {a['joints']} "
                            f"vs pinocchio {want_names}")
            errs = {k: math.nan for k in QUANTITIES}  # not compared
            break
        for k in QUANTITIES:
            ours = np.asarray(a[k], dtype=float)
            pin_v = r[k]
            if ours.shape != pin_v.shape:
                die(f"{name}: '{k}' of answer #{si} has shape {ours.shape}, "
                    f"expected {pin_v.shape} (nv={nv})")
            e = np.abs(ours - pin_v) / np.maximum(1.0, np.abs(pin_v))
            e = np.where(np.isfinite(e), e, np.inf)
            m = float(e.max()) if e.size else 0.0
            if m > errs[k] or (math.isinf(m) and where[k] is None):
                errs[k] = m
                idx = np.unravel_index(int(np.argmax(e)), e.shape)
                where[k] = (si, tuple(int(i) for i in idx),
                            float(ours[idx]), float(pin_v[idx]))
    return errs, where, problems


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--oaca", default="target/release/oaca",
                    help="oaca binary; a relative path is taken from the repo root "
                         "unless it exists relative to the current directory")
    ap.add_argument("-n", "--samples", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--tol", type=float, default=1e-9)
    ap.add_argument("--robot", action="append", choices=sorted(ROBOTS),
                    help="robot(s) from example-robot-data (default: all three)")
    ap.add_argument("--urdf", action="append", default=[],
                    help="extra URDF file(s) to validate")
    ap.add_argument("--keep", metavar="DIR",
                    help="keep the batch files and oaca's answers in DIR")
    ap.add_argument("--report", metavar="FILE", help="write the errors as JSON")
    args = ap.parse_args()

    import_pinocchio()
    import numpy as np  # noqa: F401
    import pinocchio as pin

    oaca = pathlib.Path(args.oaca)
    if not oaca.is_absolute():
        oaca = oaca.resolve() if oaca.exists() else REPO_ROOT / oaca
    check_oaca(oaca)

    targets = []
    names = args.robot if args.robot else ([] if args.urdf else list(ROBOTS))
    if names:
        rd = robots_dir()
        targets += [(n, rd / ROBOTS[n]) for n in names]
    targets += [(pathlib.Path(u).stem, pathlib.Path(u).resolve()) for u in args.urdf]

    print(f"pinocchio {pin.__version__}; oaca {oaca}; N={args.samples} seed={args.seed} "
          f"tol={args.tol:g}")
    print("error = max over samples/elements of |ours - pin| / max(1, |pin|)")
    failed = []
    report = {}
    for name, urdf in targets:
        if not urdf.is_file():
            die(f"URDF not found: {urdf}")
        model = pin.buildModelFromUrdf(str(urdf))
        states = sample_states(model, args.samples, args.seed + zlib.crc32(name.encode()))
        ref = pinocchio_reference(model, states)
        answers = run_oaca(oaca, urdf, states, args.keep, name)
        errs, where, problems = compare(name, model, states, ref, answers)
        ok = not problems and all(errs[k] <= args.tol for k in QUANTITIES)
        print(f"\n{name}  ({urdf.name}, nv={model.nv}, joints: {', '.join(model.names[1:])})")
        print(f"  {'quantity':<16}{'max error':>12}  result")
        for k in QUANTITIES:
            res = ("not compared" if math.isnan(errs[k])
                   else "ok" if errs[k] <= args.tol else "FAIL")
            extra = ""
            if res == "FAIL" and where[k]:
                si, idx, o, p = where[k]
                extra = f"  (sample {si}, index {idx}: ours {o:.17g}, pin {p:.17g})"
            print(f"  {k:<16}{errs[k]:>12.3e}  {res}{extra}")
        for p in problems:
            print(f"  FAIL: {p}")
        report[name] = {"urdf": str(urdf), "nv": model.nv, "ok": ok,
                        "errors": {k: (None if math.isnan(e) else e) for k, e in errs.items()}, "problems": problems}
        if not ok:
            failed.append(name)
    if args.report:
        pathlib.Path(args.report).write_text(json.dumps(report, indent=2) + "\n")
    if failed:
        print(f"\nvalidate_pinocchio: FAILED for {', '.join(failed)} "
              f"(tolerance {args.tol:g})", file=sys.stderr)
        print(f"{len(targets) - len(failed)} passed, {len(failed)} failed")
        return 1
    print(f"\nvalidate_pinocchio: all {len(targets)} robots agree with Pinocchio "
          f"within {args.tol:g}")
    print(f"{len(targets)} passed, 0 failed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
