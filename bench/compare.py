#!/usr/bin/env python3
"""Side-by-side speed of oaca's dynamics and Pinocchio's, on the same URDFs.

    bench/compare.sh [URDF ...] [--oaca PATH] [--variants native,prebuilt]
                     [--repeats 2] [--strict] [--json FILE] [--pin-only]

Default URDFs: UR5 and Panda from example-robot-data (pip wheel, see
scripts/pinocchio_env.sh). For each URDF, back to back, --repeats times:
`oaca bench dynamics --urdf FILE` (its LAST stdout line is one JSON object
{"rnea_us":..,"crba_us":..,"aba_us":..}), then bench/pinocchio_bench (each
variant in --variants, built by bench/build_pinocchio_bench.sh). Both sides
time ~100k calls cycling over 256 random states, median of 5 rounds; this
script keeps the minimum over the repeats (and, for Pinocchio, over the
variants and over its LOCAL/WORLD conventions: Pinocchio at its best).
Pinocchio's CRBA time includes filling the lower triangle, since oaca returns
the full symmetric matrix.

Targets (ratio ours / Pinocchio): RNEA <= 0.6, CRBA <= 0.8, ABA <= 0.8.
Exit status: 0 (a missed target or a missing `oaca bench dynamics` is reported
but not fatal) unless --strict, where either makes it 1; 2 on a usage or build
error.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys

REPO_ROOT = pathlib.Path(__file__).resolve().parent.parent
OPS = ["rnea", "crba", "aba"]
TARGETS = {"rnea": 0.6, "crba": 0.8, "aba": 0.8}
DEFAULT_ROBOTS = ["ur_description/urdf/ur5_robot.urdf", "panda_description/urdf/panda.urdf"]


def log(msg: str) -> None:
    print(f"compare: {msg}", file=sys.stderr, flush=True)


def die(msg: str, code: int = 2):
    log(f"error: {msg}")
    sys.exit(code)


def venv_python() -> pathlib.Path:
    out = subprocess.run([str(REPO_ROOT / "scripts/pinocchio_env.sh")], check=True,
                         capture_output=True, text=True, stdin=subprocess.DEVNULL)
    return pathlib.Path(out.stdout.strip().splitlines()[-1]) / "bin" / "python"


def robots_dir(py: pathlib.Path) -> pathlib.Path:
    code = ("import sysconfig; print(sysconfig.get_paths()['purelib'] + "
            "'/cmeel.prefix/share/example-robot-data/robots')")
    return pathlib.Path(subprocess.run([str(py), "-c", code], check=True, capture_output=True,
                                       text=True).stdout.strip())


def last_json(stdout: str, what: str) -> dict:
    lines = [ln for ln in stdout.strip().splitlines() if ln.strip()]
    if not lines:
        raise RuntimeError(f"{what} printed nothing")
    try:
        d = json.loads(lines[-1])
    except json.JSONDecodeError as e:
        raise RuntimeError(f"{what}: last stdout line is not JSON ({e}): {lines[-1][:200]}")
    missing = [f"{op}_us" for op in OPS if f"{op}_us" not in d]
    if missing:
        raise RuntimeError(f"{what}: JSON lacks {missing}")
    return d


def oaca_status(oaca: pathlib.Path) -> str | None:
    """None when `oaca bench dynamics --urdf` is usable, else why not."""
    if not oaca.exists():
        return f"oaca binary not found at {oaca} (cargo build --release -p oaca-cli)"
    try:
        p = subprocess.run([str(oaca), "bench", "dynamics", "--help"], capture_output=True,
                           text=True, timeout=60, stdin=subprocess.DEVNULL)
    except OSError as e:
        return f"cannot run {oaca}: {e}"
    if p.returncode != 0:
        first = (p.stderr or p.stdout).strip().splitlines()
        return (f"{oaca} has no `bench dynamics` yet "
                f"(exit {p.returncode}: {first[0] if first else 'no output'})")
    if "--urdf" not in p.stdout + p.stderr:
        return f"{oaca} has no `bench dynamics --urdf` yet (its --help does not mention --urdf)"
    return None


def run(cmd, what) -> dict:
    p = subprocess.run([str(c) for c in cmd], capture_output=True, text=True,
                       stdin=subprocess.DEVNULL, timeout=1800)
    if p.returncode != 0:
        raise RuntimeError(f"{what} failed (exit {p.returncode}): {p.stderr.strip()[-2000:]}")
    return last_json(p.stdout, what)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("urdfs", nargs="*", help="URDF files (default: UR5 and Panda)")
    ap.add_argument("--oaca", default="target/release/oaca",
                    help="oaca binary; relative paths are taken from the repo root "
                         "unless they exist relative to the current directory")
    ap.add_argument("--variants", default="native,prebuilt",
                    help="Pinocchio bench builds to run (native, generic, prebuilt)")
    ap.add_argument("--repeats", type=int, default=2, help="alternations ours/pin (default 2)")
    ap.add_argument("--pin-only", action="store_true", help="skip oaca, time Pinocchio only")
    ap.add_argument("--strict", action="store_true",
                    help="exit 1 if a target is missed or oaca's bench is unavailable")
    ap.add_argument("--json", metavar="FILE", help="also write all results as JSON")
    args = ap.parse_args()

    py = venv_python()
    urdfs = [pathlib.Path(u).resolve() for u in args.urdfs]
    if not urdfs:
        rd = robots_dir(py)
        urdfs = [rd / r for r in DEFAULT_ROBOTS]
    for u in urdfs:
        if not u.is_file():
            die(f"URDF not found: {u}")

    variants = [v for v in args.variants.split(",") if v]
    pin_bins = {}
    for v in variants:
        p = subprocess.run([str(REPO_ROOT / "bench/build_pinocchio_bench.sh"), v],
                           stdout=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL)
        if p.returncode != 0:
            die(f"building the Pinocchio bench ({v}) failed")
        pin_bins[v] = p.stdout.strip().splitlines()[-1]

    oaca = pathlib.Path(args.oaca)
    if not oaca.is_absolute():
        oaca = oaca.resolve() if oaca.exists() else REPO_ROOT / oaca
    why_no_oaca = "skipped (--pin-only)" if args.pin_only else oaca_status(oaca)
    if why_no_oaca:
        log(f"oaca side unavailable: {why_no_oaca}; timing Pinocchio only")

    results = {}
    for u in urdfs:
        name = u.stem
        ours_runs, pin_runs = [], []
        for rep in range(args.repeats):
            if not why_no_oaca:
                log(f"{name}: oaca run {rep + 1}/{args.repeats}")
                ours_runs.append(run([oaca, "bench", "dynamics", "--urdf", u],
                                     f"oaca bench dynamics ({name})"))
            for v, b in pin_bins.items():
                log(f"{name}: pinocchio ({v}) run {rep + 1}/{args.repeats}")
                d = run([b, u], f"pinocchio_bench {v} ({name})")
                d["variant"] = v
                pin_runs.append(d)
        r = {"urdf": str(u), "ours_runs": ours_runs, "pin_runs": pin_runs, "ops": {}}
        for op in OPS:
            k = f"{op}_us"
            best = min(pin_runs, key=lambda d: d[k])
            pin_us = best[k]
            conv = ""
            if op != "rnea":
                conv = "local" if best[f"{op}_local_us"] <= best[f"{op}_world_us"] else "world"
            ours_us = min(d[k] for d in ours_runs) if ours_runs else None
            ratio = ours_us / pin_us if ours_us is not None else None
            r["ops"][op] = {"ours_us": ours_us, "pin_us": pin_us, "ratio": ratio,
                            "target": TARGETS[op],
                            "pass": (ratio <= TARGETS[op]) if ratio is not None else None,
                            "pin_best": best["variant"] + (f"/{conv}" if conv else "")}
        results[name] = r

    # Table.
    print(f"Pinocchio {pin_runs[0].get('pinocchio', '?')} builds: {', '.join(variants)}; "
          f"min over {args.repeats} alternating runs; us per call "
          "(median of 5 rounds of ~100k calls over 256 random states); "
          "Pinocchio CRBA includes filling the lower triangle")
    load = os.getloadavg()
    print(f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} cpus "
          "(timings are noisy when the machine is busy)")
    if why_no_oaca:
        print(f"oaca: {why_no_oaca}")
    w = max([16] + [len(n) + 2 for n in results])
    hdr = f"{'robot':<{w}}{'op':<6}{'ours us':>10}{'pin us':>10}{'ours/pin':>10}{'target':>8}  result  pin best"
    print(hdr)
    print("-" * len(hdr))
    failed = []
    for name, r in results.items():
        for op in OPS:
            o = r["ops"][op]
            ours = f"{o['ours_us']:.3f}" if o["ours_us"] is not None else "-"
            ratio = f"{o['ratio']:.3f}" if o["ratio"] is not None else "-"
            res = "-" if o["pass"] is None else ("pass" if o["pass"] else "FAIL")
            if o["pass"] is False:
                failed.append(f"{name}/{op}")
            print(f"{name:<{w}}{op:<6}{ours:>10}{o['pin_us']:>10.3f}{ratio:>10}"
                  f"{'<= ' + str(o['target']):>8}  {res:<6}  {o['pin_best']}")
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(results, indent=2) + "\n")
    if failed:
        print(f"targets missed: {', '.join(failed)}")
    if args.strict and (failed or why_no_oaca):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
