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

MUJOCO_VERSION="4.0.1"

REPO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${OACA_MUJOCO_VENV:-.venv-mujoco}"
case "$VENV" in
  /*) ;;
  *) VENV="$REPO_ROOT/$VENV" ;;
esac

log() { echo "mujoco_env: $*" >&2; }

mkdir -p "$VENV"
LOCK="$VENV/.oaca-lock"
exec 9>"$LOCK"
if command -v flock >/dev/null 2>&1; then
  flock -w 1800 9 || { log "timed out waiting for lock $LOCK"; exit 1; }
fi

STAMP="$VENV/.oaca-mujoco-stamp"
WANT="mujoco==$MUJOCO_VERSION mujoco-core==$MUJOCO_VERSION"
CHECK="import mujoco, sys; sys.exit(0 if mujoco.__version__ == '$MUJOCO_VERSION' else 1)"

if [[ -f "$STAMP" && "$(cat "$STAMP")" == "$WANT" && -x "$VENV/bin/python" ]] \
   && "$VENV/bin/python" -c "$CHECK" >/dev/null 2>&1; then
  echo "$VENV"
  exit 0
fi

PYTHON="${PYTHON:-python3}"
if [[ ! -x "$VENV/bin/python" ]]; then
  log "creating venv at $VENV"
  if ! "$PYTHON" -m venv "$VENV" >&2; then
    log "'$PYTHON -m venv' failed; on Debian: apt-get install -y python3-venv"
    exit 1
  fi
fi

export PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_INPUT=1
log "installing $WANT"
"$VENV/bin/python" -m pip install -q --upgrade pip </dev/null >&2
"$VENV/bin/python" -m pip install -q $WANT </dev/null >&2
"$VENV/bin/python" -c "$CHECK" >&2 || { log "mujoco $MUJOCO_VERSION not importable after install"; exit 1; }
echo "$WANT" >"$STAMP"
echo "$VENV"
