#!/usr/bin/env bash
# Create (idempotently) the venv that tests the Python package, and install the package
# into it from python/ (`pip install ./python`, which builds it with maturin).
#
#   scripts/python_env.sh               # prints the venv path on stdout
#   OACA_PY_VENV=/some/dir scripts/python_env.sh
#
# The venv defaults to <repo>/.venv-py (gitignored). It holds what the tests and examples
# use beside the package: pytest, Pinocchio (the dynamics' reference), MuJoCo and
# matplotlib (examples/python/mujoco_ur5.py) and Ray (examples/python/ray_sweep.py), at
# pinned versions. The package itself is reinstalled on every call, so it is the tree's.
set -euo pipefail

source "$(dirname "${BASH_SOURCE[0]}")/venv_lib.sh"
venv_open python_env "${OACA_PY_VENV:-.venv-py}"

WANT="pytest==9.2.0 numpy==2.4.6 pyarrow==26.0.1 pin==4.1.0 mujoco==4.0.1 mujoco-core==4.0.1 matplotlib==3.11.2 ray==2.61.0 mypy==2.5.0"

export PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_INPUT=1
if [[ ! -x "$VENV/bin/python" ]]; then
  venv_new
  "$VENV/bin/python" -m pip install -q --upgrade pip </dev/null >&2
  # What the README promises: the package and its dependencies into a fresh venv.
  log "pip install ./python"
  "$VENV/bin/python" -m pip install -q "$REPO_ROOT/python" </dev/null >&2
else
  log "pip install ./python (again: the tree may have changed)"
  "$VENV/bin/python" -m pip install -q --force-reinstall --no-deps "$REPO_ROOT/python" </dev/null >&2
fi
STAMP="$VENV/.oaca-python-stamp"
if [[ ! -f "$STAMP" || "$(cat "$STAMP")" != "$WANT" ]]; then
  log "installing $WANT"
  "$VENV/bin/python" -m pip install -q $WANT </dev/null >&2
  echo "$WANT" >"$STAMP"
fi
"$VENV/bin/python" -c "import oaca" >&2 || { log "oaca not importable after install"; exit 1; }
echo "$VENV"
