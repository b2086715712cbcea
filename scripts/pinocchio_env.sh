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

source "$(dirname "${BASH_SOURCE[0]}")/venv_lib.sh"
venv_open pinocchio_env "${OACA_VENV:-.venv}"

CHECK='import pinocchio, cmeel, pathlib, sys; p = pathlib.Path(cmeel.__file__).resolve().parent.parent / "cmeel.prefix/share/example-robot-data/robots"; sys.exit(0 if (p / "ur_description").is_dir() else 1)'
WANT="pin==$PIN_VERSION example-robot-data==$ERD_VERSION cmeel-eigen==$EIGEN_VERSION cmeel-urdfdom-headers==$URDFDOM_HEADERS_VERSION"
venv_pinned .oaca-pinocchio-stamp "$WANT" "$CHECK" "pinocchio / example-robot-data"
