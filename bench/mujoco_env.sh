#!/usr/bin/env bash
# Create (idempotently) the Python venv holding MuJoCo, the reference for the
# cost of one simulated period (bench/mujoco_step.py).
#
#   bench/mujoco_env.sh                 # prints the venv path on stdout
#   OACA_MUJOCO_VENV=/some/dir bench/mujoco_env.sh
#
# The venv defaults to <repo>/.venv-mujoco (gitignored). A relative
# OACA_MUJOCO_VENV is taken relative to the repo root. Safe to run concurrently
# (flock) and with no stdin.
set -euo pipefail

source "$(dirname "${BASH_SOURCE[0]}")/../scripts/venv_lib.sh"
venv_open mujoco_env "${OACA_MUJOCO_VENV:-.venv-mujoco}"

MUJOCO_VERSION="4.0.1"
WANT="mujoco==$MUJOCO_VERSION mujoco-core==$MUJOCO_VERSION"
CHECK="import mujoco, sys; sys.exit(0 if mujoco.__version__ == '$MUJOCO_VERSION' else 1)"
venv_pinned .oaca-mujoco-stamp "$WANT" "$CHECK" "mujoco $MUJOCO_VERSION"
