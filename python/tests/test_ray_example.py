"""examples/python/ray_sweep.py: a sweep run as Ray tasks, one per shard, gives the table of
the sweep run whole, `oaca.sweep(path)`'s and the CLI's `results.parquet`.

Ray runs locally with 2 CPUs in its own temporary directory, and the tests check that no Ray
process is left behind. About 20 s, most of it two Ray start-ups: the example run as a
script, and one Ray shared by the other tests. Needs ray (2.61.0) and pyarrow (26.0.1);
skipped without ray. The CLI's table is compared too when $OACA_BIN or target/release/oaca
exists.
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

ray = pytest.importorskip("ray")
pa = pytest.importorskip("pyarrow")
import pyarrow.compute as pc  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402

import oaca  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "examples" / "python" / "ray_sweep.py"
RUNS = 26

# 26 half-second runs of two parts: the two-link arm over alpha and random initial errors,
# and the UR5. The parts differ in joint count and in their keys, so the table has null
# cells (the two-link rows' joints 3 to 6, the UR5 rows' alpha and initial error), and
# `stopped` is null in every row.
SWEEP = """
name = "ray-example"
[[axis]]
key = "duration"
values = [0.5]
[[axis]]
key = "controller.kind"
values = ["oaca", "pd"]

[[part]]
name = "two-link"
base = {two_link}
[[part.axis]]
key = "controller.alpha"
linspace = [10.0, 100.0, 4]
[part.random]
samples = 3
seed = 7
[[part.random.axis]]
key = "initial.error"
uniform = [-0.5, 0.5]
length = 2

[[part]]
name = "ur5"
base = {ur5}
"""

# Valid as a file, but every run has a negative mass scale.
BAD_SWEEP = """
name = "ray-example-bad"
base = {two_link}
[[axis]]
key = "plant.mass_scale"
values = [-2.0, 1.0]
"""


def toml_path(p: Path) -> str:
    return json.dumps(str(p))  # a TOML basic string


def oaca_bin() -> Path | None:
    env = os.environ.get("OACA_BIN")
    if env:
        return Path(env)
    p = REPO / "target" / "release" / "oaca"
    return p if p.is_file() else None


def ray_processes(tmpdir: str) -> list[str]:
    """The live processes started with RAY_TMPDIR=tmpdir: every process of that Ray."""
    marker = f"RAY_TMPDIR={tmpdir}".encode()
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            with open(f"/proc/{pid}/environ", "rb") as f:
                env = f.read().split(b"\0")
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue  # gone, or not ours
        if marker in env:  # a zombie's environ reads empty
            found.append(f"{pid} {cmd[:120]}")
    return found


def assert_no_ray_left(tmpdir: str) -> None:
    if not os.path.isdir("/proc"):
        return
    deadline = time.monotonic() + 15
    while (left := ray_processes(tmpdir)) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not left, "Ray processes left behind:\n" + "\n".join(left)


def make_ray_tmpdir():
    """A Ray temporary directory of our own: short (Unix socket paths are at most 107
    bytes), apart from any other Ray on the machine, and a mark on every process."""
    d = tempfile.mkdtemp(prefix="oaca-ray-", dir="/tmp")
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture
def ray_tmpdir():
    """For a test that starts a Ray of its own."""
    yield from make_ray_tmpdir()


@pytest.fixture(scope="module")
def module_ray_tmpdir():
    """For local_ray."""
    yield from make_ray_tmpdir()


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory):
    d = tmp_path_factory.mktemp("ray_sweep")
    paths = {
        "two_link": toml_path(REPO / "examples" / "fig10_discontinuous.toml"),
        "ur5": toml_path(REPO / "examples" / "ur5_joint_steps.toml"),
    }
    (d / "sweep.toml").write_text(SWEEP.format(**paths))
    (d / "bad.toml").write_text(BAD_SWEEP.format(**paths))
    return d


@pytest.fixture(scope="module")
def whole(sweeps):
    """The sweep run whole, in this process."""
    table = oaca.sweep(str(sweeps / "sweep.toml"), jobs=2)
    assert table.num_rows == RUNS
    return table


@pytest.fixture(scope="module")
def cli(sweeps, tmp_path_factory):
    """The CLI's results.parquet for the sweep run whole, or None without the binary."""
    exe = oaca_bin()
    if exe is None:
        return None
    out = tmp_path_factory.mktemp("cli")
    subprocess.run(
        [str(exe), "sweep", "run", str(sweeps / "sweep.toml"), "--out", str(out), "--jobs", "2"],
        check=True, capture_output=True, timeout=120,
    )
    return pq.read_table(out / "results.parquet")


@pytest.fixture(scope="module")
def example():
    spec = importlib.util.spec_from_file_location("ray_sweep", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def local_ray(module_ray_tmpdir):
    """One local Ray with 2 CPUs for the in-process tests; none of it is left afterwards."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("RAY_TMPDIR", module_ray_tmpdir)
        mp.delenv("RAY_ADDRESS", raising=False)
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
        try:
            yield
        finally:
            ray.shutdown()
    assert_no_ray_left(module_ray_tmpdir)


def assert_same(got, want, what: str) -> None:
    """`got` equals `want`: the schema (names, types, nullability) and every value.

    Table.equals counts nulls at the same places as equal, whatever the chunks, but NaN is
    never equal to NaN, not even in the same array. oaca writes a non-finite metric as null,
    so the tables must hold no NaN, and then equals is exact.
    """
    assert got.schema.equals(want.schema), f"{what}: the schemas differ:\n{got.schema}\n--\n{want.schema}"
    for name, col in zip(want.column_names, want.columns):
        if pa.types.is_floating(col.type):
            assert not pc.any(pc.is_nan(col)).as_py(), f"{what}: NaN in {name}"
    if not got.equals(want):
        bad = [n for n in want.column_names if not got.column(n).equals(want.column(n))]
        pytest.fail(f"{what}: the values differ in {bad[:10]}")


# Runs first, before local_ray starts the shared Ray, so that two Rays do not share the CPUs.
def test_the_script_starts_ray_runs_the_shards_and_stops_ray(sweeps, whole, cli, ray_tmpdir, tmp_path):
    out = tmp_path / "results.parquet"
    env = dict(os.environ, RAY_TMPDIR=ray_tmpdir)
    env.pop("RAY_ADDRESS", None)
    p = subprocess.run(
        [sys.executable, str(EXAMPLE), str(sweeps / "sweep.toml"), "--out", str(out),
         "--shards", "3", "--num-cpus", "2"],
        capture_output=True, text=True, timeout=180, env=env,
    )
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith(f"{RUNS} runs, 3 shards, "), p.stdout
    assert_no_ray_left(ray_tmpdir)
    table = pq.read_table(out)
    assert_same(table, whole, "3 shards as a script against oaca.sweep whole")
    if cli is not None:
        assert_same(table, cli, "3 shards as a script against the CLI")
    assert sorted(os.listdir(tmp_path)) == ["results.parquet"]


@pytest.mark.parametrize("shards", [1, 2, 3, RUNS + 2])
def test_the_shards_concatenated_are_the_whole_sweep(local_ray, example, sweeps, whole, cli, shards, tmp_path):
    out = tmp_path / "results.parquet"
    assert example.main([str(sweeps / "sweep.toml"), "--out", str(out), "--shards", str(shards)]) == 0
    table = pq.read_table(out)
    assert_same(table, whole, f"{shards} shards against oaca.sweep whole")
    if cli is not None:
        assert_same(table, cli, f"{shards} shards against the CLI")
    # The table in memory, before Parquet, too.
    assert_same(example.run_sweep(str(sweeps / "sweep.toml"), shards), whole, "run_sweep")


def test_two_cpus_a_task_and_two_threads_each(local_ray, example, sweeps, whole, tmp_path):
    out = tmp_path / "results.parquet"
    argv = [str(sweeps / "sweep.toml"), "--out", str(out), "--shards", "2", "--jobs-per-task", "2"]
    assert example.main(argv) == 0
    assert_same(pq.read_table(out), whole, "2 shards of 2 jobs")


def test_an_invalid_sweep_fails_with_oacas_message_and_writes_nothing(local_ray, example, sweeps, tmp_path, capsys):
    out = tmp_path / "results.parquet"
    assert example.main([str(sweeps / "bad.toml"), "--out", str(out), "--shards", "2"]) == 2
    err = capsys.readouterr().err
    assert "error: " in err and "plant.mass_scale" in err, err
    assert os.listdir(tmp_path) == []
    with pytest.raises(ValueError, match="plant.mass_scale"):
        example.run_sweep(str(sweeps / "bad.toml"), 2)


def test_a_failed_write_leaves_the_old_file_and_no_temporary(example, tmp_path, monkeypatch):
    out = tmp_path / "results.parquet"
    out.write_bytes(b"old")

    def fail(table, where, **kw):
        where.write(b"half a file")
        raise OSError("disk full")

    monkeypatch.setattr(example.pq, "write_table", fail)
    with pytest.raises(OSError, match="disk full"):
        example.write_atomic(pa.table({"run": [0]}), str(out))
    assert os.listdir(tmp_path) == ["results.parquet"]
    assert out.read_bytes() == b"old"
