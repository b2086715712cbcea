#!/usr/bin/env python3
"""An oaca sweep on a Ray cluster: one Ray task per shard, one Parquet file for the whole.

    python examples/python/ray_sweep.py SWEEP.toml --out results.parquet
        [--shards N] [--address ADDR] [--jobs-per-task J] [--num-cpus C]

The sweep runs as N Ray tasks. Task k computes the shard k/N (the runs with
run % N == k - 1, as `oaca sweep run --shard k/N`) with `oaca.sweep(path, shard=(k, N),
jobs=J)` and asks Ray for J CPUs. The shards' tables are concatenated and sorted by `run`:
the table is the one `oaca.sweep(path)` or `oaca sweep run` gives for the whole sweep, and
it is written to OUT atomically (a temporary file in OUT's directory, then a rename). One
line on stdout gives the runs, the shards and the time.

N defaults to the cluster's CPUs divided by J, and J to 1. Each shard's table is held in
Ray's object store and then in this process, about a kilobyte a run. Ray runs its tasks at
nice 15: on a machine busy with other work they get less CPU than `oaca sweep run` would
(RAY_worker_niceness=0 in the environment of `ray start` or of this script lifts that).

Install (Python 3.9 or later):

    pip install ./python ray        # or "ray[default]" for the dashboard

On a laptop, Ray starts on this machine with all its cores (or C of them) and stops at the
end:

    python examples/python/ray_sweep.py studies/ruckig.toml --out ruckig.parquet

On a cluster, start Ray on the nodes (`ray start --head` on one, `ray start
--address=HEAD:6379` on the others), then on the head node:

    python examples/python/ray_sweep.py studies/ruckig.toml --out ruckig.parquet \\
        --address auto --jobs-per-task 4

The tasks read the sweep file themselves, on whichever node they run: they get its absolute
path, not its content. The sweep file, its base configs and every file they name (URDFs,
trajectory CSVs, by relative paths) must therefore be at the same path on every node: the
repository checked out at the same place everywhere, or on a shared filesystem. The oaca
package must be installed on every node too. The result does not depend on which node
computes which shard.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time

import pyarrow as pa
import pyarrow.parquet as pq
import ray


def run_sweep(path: str, shards: int, jobs_per_task: int = 1, log=None) -> pa.Table:
    """The sweep's table, computed as `shards` Ray tasks on the running Ray.

    Raises ValueError with oaca's message when the sweep is invalid (every shard checks
    every run, so a bad sweep fails in every task; the first failure cancels the others).
    """
    path = os.path.abspath(path)

    # Defined here, not at module level, so that Ray ships the function by value: the
    # workers need oaca, not this file.
    def shard(k: int, n: int, jobs: int) -> tuple[pa.Table, float]:
        import oaca

        start = time.perf_counter()
        table = oaca.sweep(path, shard=(k, n), jobs=jobs)
        return table, time.perf_counter() - start

    task = ray.remote(shard).options(num_cpus=jobs_per_task)
    refs = {task.remote(k, shards, jobs_per_task): k for k in range(1, shards + 1)}
    tables: dict[int, pa.Table] = {}
    pending = list(refs)
    while pending:
        done, pending = ray.wait(pending, num_returns=1)
        k = refs[done[0]]
        try:
            table, seconds = ray.get(done[0])
        except Exception as e:
            for ref in pending:
                ray.cancel(ref)
            cause = getattr(e, "cause", None) or e
            if isinstance(cause, ValueError):
                raise ValueError(str(cause)) from None
            raise
        tables[k] = table
        if log:
            log(f"shard {k}/{shards}: {table.num_rows} runs in {seconds:.2f} s")

    for k, table in tables.items():
        runs = table.column("run").to_pylist()
        if any(r % shards != k - 1 for r in runs):
            raise RuntimeError(f"shard {k}/{shards} returned runs of another shard")
    table = pa.concat_tables([tables[k] for k in sorted(tables)]).sort_by("run")
    if table.column("run").to_pylist() != list(range(table.num_rows)):
        raise RuntimeError("the shards' runs are not 0, 1, ... each once")
    return table


def write_atomic(table: pa.Table, out: str) -> None:
    """Writes `table` to the Parquet file `out` through a temporary file and a rename."""
    directory = os.path.dirname(os.path.abspath(out))
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{os.path.basename(out)}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            pq.write_table(table, f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, out)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def positive(s: str) -> int:
    n = int(s)
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {n}")
    return n


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        description="Runs an oaca sweep as Ray tasks, one per shard, into one Parquet file."
    )
    p.add_argument("sweep", help="the sweep file (SWEEP.toml)")
    p.add_argument("--out", required=True, help="the Parquet file to write")
    p.add_argument("--shards", type=positive, help="Ray tasks (default: the cluster's CPUs / J)")
    p.add_argument("--address", help="a running Ray cluster (or 'auto'); default: a local Ray")
    p.add_argument("--jobs-per-task", type=positive, default=1, metavar="J",
                   help="threads per task, and the CPUs it asks Ray for (default: 1)")
    p.add_argument("--num-cpus", type=positive, metavar="C",
                   help="CPUs of the local Ray (default: all); not with --address")
    args = p.parse_args(argv)
    if args.address and args.num_cpus:
        p.error("--num-cpus sets up a local Ray; a cluster's nodes give their own CPUs")
    if not os.path.isfile(args.sweep):
        p.error(f"no sweep file {args.sweep}")

    def log(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    start = time.perf_counter()
    ours = not ray.is_initialized()  # a caller's Ray (a test's, say) is used and left running
    if ours:
        if args.address:
            ray.init(address=args.address)
        else:
            ray.init(num_cpus=args.num_cpus)
    try:
        ray_start = time.perf_counter() - start
        cpus = int(ray.cluster_resources().get("CPU", 1))
        if args.jobs_per_task > cpus:
            log(f"warning: J = {args.jobs_per_task} > the cluster's {cpus} CPUs: no task can start")
        shards = args.shards or max(1, cpus // args.jobs_per_task)
        t = time.perf_counter()
        try:
            table = run_sweep(args.sweep, shards, args.jobs_per_task, log=log)
        except ValueError as e:
            log(f"error: {e}")
            return 2
        seconds = time.perf_counter() - t
        write_atomic(table, args.out)
    finally:
        if ours:
            ray.shutdown()
    print(f"{table.num_rows} runs, {shards} shards, {seconds:.2f} s "
          f"(Ray start {ray_start:.2f} s, {time.perf_counter() - start:.2f} s in all) -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
