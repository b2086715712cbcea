# Sourced, not run, by the scripts that make a pinned venv (scripts/pinocchio_env.sh,
# bench/mujoco_env.sh, scripts/python_env.sh): where the venv is, its lock, its creation
# and the install of a pinned package list.
#
#   venv_open NAME DIR          # VENV=DIR (relative: to the repo root), made and locked;
#                               # NAME prefixes every log line
#   venv_new                    # a new venv at $VENV
#   venv_pinned STAMP "PINS" 'CHECK' WHAT
#                               # pip install PINS unless the stamp file STAMP in $VENV
#                               # names them and the Python CHECK passes; prints $VENV

REPO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PYTHON="${PYTHON:-python3}"

log() { echo "$VENV_NAME: $*" >&2; }

venv_open() {
  VENV_NAME="$1"
  VENV="$2"
  case "$VENV" in
    /*) ;;
    *) VENV="$REPO_ROOT/$VENV" ;;
  esac
  # The lock lives inside the venv folder so nothing else appears in the repo.
  mkdir -p "$VENV"
  local lock="$VENV/.oaca-lock"
  # Everything after this runs under an exclusive lock so that two callers do not
  # build the same venv at once; the second waits and then finds it ready.
  exec 9>"$lock"
  if command -v flock >/dev/null 2>&1; then
    flock -w 1800 9 || { log "timed out waiting for lock $lock"; exit 1; }
  fi
}

venv_new() {
  log "creating venv at $VENV"
  if ! "$PYTHON" -m venv "$VENV" >&2; then
    log "'$PYTHON -m venv' failed; on Debian: apt-get install -y python3-venv"
    exit 1
  fi
}

venv_pinned() {
  local stamp="$VENV/$1" pins="$2" check="$3" what="$4"
  if [[ -f "$stamp" && "$(cat "$stamp")" == "$pins" && -x "$VENV/bin/python" ]] \
     && "$VENV/bin/python" -c "$check" >/dev/null 2>&1; then
    echo "$VENV"
    return
  fi
  [[ -x "$VENV/bin/python" ]] || venv_new
  export PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_INPUT=1
  log "installing $pins"
  "$VENV/bin/python" -m pip install -q --upgrade pip </dev/null >&2
  # shellcheck disable=SC2086 # one word a pin
  "$VENV/bin/python" -m pip install -q $pins </dev/null >&2
  "$VENV/bin/python" -c "$check" >&2 || { log "$what not importable after install"; exit 1; }
  echo "$pins" >"$stamp"
  echo "$VENV"
}
