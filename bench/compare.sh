#!/usr/bin/env bash
# Speed comparison oaca vs Pinocchio; see bench/compare.py for the method.
#   bench/compare.sh [URDF ...] [--oaca PATH] [--variants native,prebuilt] [--strict]
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
exec python3 "$HERE/compare.py" "$@"
