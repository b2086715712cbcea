"""Shared paths and fixtures of the package's tests."""

import os
import pathlib
import subprocess
import threading
import time

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
URDF = REPO / "crates" / "dynamics" / "tests" / "urdf"
UR5 = URDF / "ur5_robot.urdf"
PANDA = URDF / "panda.urdf"
EXAMPLES = REPO / "examples"


def oaca_bin() -> pathlib.Path:
    """The command line `oaca`: $OACA_BIN, else the release build in target/."""
    path = pathlib.Path(os.environ.get("OACA_BIN", REPO / "target" / "release" / "oaca"))
    if not path.is_file():
        pytest.skip(f"the oaca command is not built ({path}): cargo build --release")
    return path


@pytest.fixture(scope="session")
def oaca_cli():
    """Runs `oaca ARGS...`, returning the finished process (stdout and stderr as text)."""
    binary = oaca_bin()

    def run(*args, check=True, cwd=None):
        p = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True,
                           cwd=cwd, stdin=subprocess.DEVNULL)
        if check and p.returncode != 0:
            raise AssertionError(f"oaca {' '.join(map(str, args))} failed:\n{p.stderr}")
        return p

    return run


def longest_pause(call):
    """Runs `call()` while another Python thread counts: the longest the counting thread
    waited between two counts, and how long the call took. A call that holds the GIL
    stops the counting for all its length."""
    done, pauses = threading.Event(), [0.0]

    def count():
        last = time.perf_counter()
        while not done.is_set():
            now = time.perf_counter()
            pauses.append(now - last)
            last = now

    ticker = threading.Thread(target=count)
    ticker.start()
    start = time.perf_counter()
    try:
        call()
    finally:
        elapsed = time.perf_counter() - start
        done.set()
        ticker.join()
    return max(pauses), elapsed
