"""The type stubs (oaca/_oaca.pyi) are the compiled module's API: mypy's stubtest compares
every class, method, parameter and default with the module itself."""

import subprocess
import sys

import pytest


def test_the_stubs_match_the_module():
    pytest.importorskip("mypy")
    p = subprocess.run([sys.executable, "-m", "mypy.stubtest", "oaca._oaca"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
