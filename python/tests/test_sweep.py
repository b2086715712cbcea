"""oaca.sweep against `oaca sweep run`: the same table, whole or from shards."""

import time

import pytest

import oaca
from conftest import EXAMPLES, longest_pause

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

SWEEP = f"""
name = "py-sweep"
base = "{(EXAMPLES / 'fig10_discontinuous.toml').as_posix()}"
[[axis]]
key = "duration"
values = [1.3]
[[axis]]
key = "controller.kind"
values = ["oaca", "pd", "ij-pid"]
[[axis]]
key = "controller.alpha"
values = [10.0, 40.0]
[random]
samples = 3
seed = 5
[[random.axis]]
key = "initial.error"
uniform = [-0.3, 0.3]
length = 2
"""


@pytest.fixture
def sweep_file(tmp_path):
    path = tmp_path / "sweep.toml"
    path.write_text(SWEEP)
    return path


def test_sweep_gives_the_command_line_s_table(oaca_cli, sweep_file, tmp_path):
    oaca_cli("sweep", "run", sweep_file, "--out", tmp_path / "cli")
    cli = pq.read_table(tmp_path / "cli" / "results.parquet")
    table = oaca.sweep(sweep_file)
    assert table.num_rows == 18
    assert table.equals(cli)
    assert table.column("run").to_pylist() == list(range(18))
    # Shards, put together in run order, are the whole sweep.
    shards = [oaca.sweep(sweep_file, shard=(k, 4), jobs=1) for k in range(1, 5)]
    assert [s.num_rows for s in shards] == [5, 5, 4, 4]
    joined = pa.concat_tables(shards).sort_by("run")
    assert joined.equals(table)


def test_a_kept_directory_resumes_and_holds_the_files(sweep_file, tmp_path):
    out = tmp_path / "kept"
    first = oaca.sweep(sweep_file, out=out, jobs=2)
    assert (out / "results.parquet").is_file() and (out / "results.csv").is_file()
    again = oaca.sweep(sweep_file, out=out)
    assert again.equals(first)
    assert oaca.sweep(sweep_file, out=out, restart=True).equals(first)


def test_a_sweep_releases_the_gil(sweep_file):
    pause, elapsed = longest_pause(lambda: oaca.sweep(sweep_file, jobs=1))
    assert pause < elapsed / 4, (pause, elapsed)


@pytest.mark.parametrize("kwargs, error, message", [
    ({"shard": (0, 2)}, ValueError, "shard: `0/2` is not K/N with 1 ≤ K ≤ N"),
    ({"shard": (3, 2)}, ValueError, "shard: `3/2` is not K/N"),
    ({"shard": 2}, TypeError, "shard must be a tuple"),
    ({"jobs": 0}, ValueError, "jobs: must be 1 to 65535, got 0"),
])
def test_bad_arguments_are_named(sweep_file, kwargs, error, message):
    with pytest.raises(error, match=message):
        oaca.sweep(sweep_file, **kwargs)


def test_a_bad_sweep_file_gives_the_command_line_s_message(oaca_cli, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(SWEEP.replace('key = "controller.alpha"', 'key = "controller.gain"'))
    cli = oaca_cli("sweep", "run", path, "--out", tmp_path / "o", check=False)
    assert cli.returncode != 0
    with pytest.raises(ValueError) as e:
        oaca.sweep(path)
    assert cli.stderr.strip() == f"error: {e.value}"
    with pytest.raises(ValueError, match="cannot read|No such file"):
        oaca.sweep(tmp_path / "missing.toml")


def stopped_after(delay, call):
    """Runs `call()`, interrupted after `delay` seconds (SIGALRM's handler raises
    KeyboardInterrupt, as Ctrl-C's does): how long the call took to stop."""
    import signal

    def interrupt(*_):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGALRM, interrupt)
    try:
        signal.setitimer(signal.ITIMER_REAL, delay)
        start = time.perf_counter()
        with pytest.raises(KeyboardInterrupt):
            call()
        return time.perf_counter() - start
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def test_ctrl_c_stops_a_sweep_which_then_resumes(tmp_path):
    """An interrupt stops the sweep at its next run; the chunks done stay, and the next
    call resumes."""
    study = EXAMPLES.parent / "studies" / "ruckig.toml"
    took = stopped_after(0.3, lambda: oaca.sweep(study, jobs=1, out=tmp_path / "out"))
    assert took < 1.5, took
    assert (tmp_path / "out" / "journal").is_file()
    assert not (tmp_path / "out" / "results.parquet").exists()
    assert oaca.sweep(study, out=tmp_path / "out").num_rows == 240


def test_ctrl_c_stops_the_check_of_a_large_sweep(tmp_path):
    """Before it runs, a sweep checks every run; Ctrl-C stops that too."""
    path = tmp_path / "many.toml"
    path.write_text(SWEEP.replace("values = [1.3]", "values = [0.002]")
                    .replace("samples = 3", "samples = 100000"))
    took = stopped_after(0.3, lambda: oaca.sweep(path, jobs=1))
    assert took < 1.5, took
