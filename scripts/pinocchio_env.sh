#!/usr/bin/env bash
# Create (idempotently) the Python venv holding Pinocchio + example-robot-data,
# used as the reference for validating and benchmarking oaca's dynamics.
#
#   scripts/pinocchio_env.sh            # prints the venv path on stdout
#   OACA_VENV=/some/dir scripts/pinocchio_env.sh
#
# The venv defaults to <repo>/.venv (gitignored). A relative OACA_VENV is taken
# relative to the repo root. Safe to run concurrently (flock) and with no stdin.
set -euo pipefail

PIN_VERSION="4.1.0"
ERD_VERSION="6.0.0"
# Header-only packages needed only to compile bench/pinocchio_bench.cpp against
# the wheel's libpinocchio (the runtime wheels do not ship Eigen or
# urdfdom_headers; these are the versions the wheels' "build" extras name).
EIGEN_VERSION="3.4.1"
URDFDOM_HEADERS_VERSION="3.0.0"

REPO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${OACA_VENV:-.venv}"
case "$VENV" in
  /*) ;;
  *) VENV="$REPO_ROOT/$VENV" ;;
esac

log() { echo "pinocchio_env: $*" >&2; }

# The lock lives inside the venv folder so nothing else appears in the repo.
mkdir -p "$VENV"
LOCK="$VENV/.oaca-lock"

# Everything below runs under an exclusive lock so that two callers do not
# build the same venv at once; the second waits and then finds it ready.
exec 9>"$LOCK"
if command -v flock >/dev/null 2>&1; then
  flock -w 1800 9 || { log "timed out waiting for lock $LOCK"; exit 1; }
fi

STAMP="$VENV/.oaca-pinocchio-stamp"
CHECK='import pinocchio, cmeel, pathlib, sys; p = pathlib.Path(cmeel.__file__).resolve().parent.parent / "cmeel.prefix/share/example-robot-data/robots"; sys.exit(0 if (p / "ur_description").is_dir() else 1)'
WANT="pin==$PIN_VERSION example-robot-data==$ERD_VERSION cmeel-eigen==$EIGEN_VERSION cmeel-urdfdom-headers==$URDFDOM_HEADERS_VERSION"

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
"$VENV/bin/python" -c "$CHECK" >&2 || { log "pinocchio / example-robot-data not importable after install"; exit 1; }
echo "$WANT" >"$STAMP"
echo "$VENV"
