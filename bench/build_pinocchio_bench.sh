#!/usr/bin/env bash
# Compile bench/pinocchio_bench.cpp against the pip wheel's Pinocchio (the venv
# made by scripts/pinocchio_env.sh) and print the binary's path. Cached: the
# binary is rebuilt only when the source, the flags or the wheel change.
#
#   bench/build_pinocchio_bench.sh [native|generic|prebuilt]   (default: native)
#
# Variants:
#   native   -O3 -march=native -DNDEBUG; RNEA/CRBA/ABA are instantiated from the
#            headers in this file, so they get -march=native. Needs
#            -DEIGEN_MAX_ALIGN_BYTES=16 -DEIGEN_MALLOC_ALREADY_ALIGNED=1 so that
#            Eigen's object layout and heap allocator match the wheel's
#            libpinocchio_parsers.so (built for baseline x86-64, 16-byte
#            alignment), which builds the Model: without them the program
#            crashes freeing the Model.
#   generic  -O3 -DNDEBUG, header instantiation (the wheel's own ISA level).
#   prebuilt -O3 -DNDEBUG -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION: the
#            algorithms run from the wheel's prebuilt libpinocchio_default.so.
#
# Env: OACA_VENV (venv, default <repo>/.venv), CXX (default g++),
#      OACA_BENCH_BUILD (output dir, default <repo>/bench/build, gitignored).
set -euo pipefail

REPO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VARIANT="${1:-native}"
VENV="$("$REPO_ROOT/scripts/pinocchio_env.sh")"
PY="$VENV/bin/python"
SITE="$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
P="$SITE/cmeel.prefix"
[[ -f "$P/include/pinocchio/config.hpp" ]] || { echo "build_pinocchio_bench: no Pinocchio headers under $P" >&2; exit 2; }
[[ -d "$P/include/eigen3" ]] || { echo "build_pinocchio_bench: no Eigen under $P/include (cmeel-eigen missing?)" >&2; exit 2; }

CXX="${CXX:-g++}"
OUT_DIR="${OACA_BENCH_BUILD:-$REPO_ROOT/bench/build}"
mkdir -p "$OUT_DIR"

# Compile definitions exported by pinocchio's CMake targets (pinocchioTargets.cmake).
DEFS=(-DPINOCCHIO_WITH_URDFDOM
      -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
      -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12
      -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3
      -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0
      -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0)
case "$VARIANT" in
  native)   FLAGS=(-O3 -march=native -DNDEBUG -DEIGEN_MAX_ALIGN_BYTES=16 -DEIGEN_MALLOC_ALREADY_ALIGNED=1) ;;
  generic)  FLAGS=(-O3 -DNDEBUG) ;;
  prebuilt) FLAGS=(-O3 -DNDEBUG -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION) ;;
  *) echo "build_pinocchio_bench: unknown variant '$VARIANT' (native|generic|prebuilt)" >&2; exit 2 ;;
esac
INCS=(-I"$P/include" -I"$P/include/eigen3" -I"$P/include/urdfdom_headers" -I"$P/include/urdfdom")
LIBS=(-L"$P/lib" -Wl,-rpath,"$P/lib" -lpinocchio_parsers -lpinocchio_default
      -lurdfdom_model -lboost_filesystem -lboost_serialization)
SRC="$REPO_ROOT/bench/pinocchio_bench.cpp"
CMD=("$CXX" -std=c++17 "${FLAGS[@]}" "${DEFS[@]}" "${INCS[@]}" "$SRC" -o "$OUT_DIR/pinocchio_bench-$VARIANT.tmp" "${LIBS[@]}")

KEY="$( { cat "$SRC"; echo "${CMD[*]}"; "$CXX" --version | head -1; cat "$SITE"/libpinocchio-*.dist-info/RECORD 2>/dev/null | head -c 100000; } | sha256sum | cut -c1-16)"
BIN="$OUT_DIR/pinocchio_bench-$VARIANT"
if [[ -x "$BIN" && "$(cat "$BIN.key" 2>/dev/null)" == "$KEY" ]]; then
  echo "$BIN"
  exit 0
fi
echo "build_pinocchio_bench: compiling $VARIANT variant (takes ~2 min)..." >&2
# -w: Eigen + GCC 12 print many false-positive -Wstringop-overread warnings with AVX-512.
if ! "${CMD[@]}" -w >"$OUT_DIR/build-$VARIANT.log" 2>&1; then
  tail -40 "$OUT_DIR/build-$VARIANT.log" >&2
  echo "build_pinocchio_bench: compilation failed (log: $OUT_DIR/build-$VARIANT.log)" >&2
  exit 1
fi
mv "$OUT_DIR/pinocchio_bench-$VARIANT.tmp" "$BIN"
echo "$KEY" >"$BIN.key"
echo "$BIN"
