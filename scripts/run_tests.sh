#!/usr/bin/env bash
# Every test: set up, build the C++ library and GoogleTest suite in build/ci and run it
# with ctest, build it again under AddressSanitizer + UndefinedBehaviorSanitizer in build/asan
# and run ctest there (the allocation-counter tests included: the counter counts under ASan),
# then lint python/ with ruff, check python/veloce_rt/_core.pyi against a fresh pybind11-stubgen
# run (scripts/stubgen.sh) and run pytest on the installed package. Exits non-zero on any failure.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh"
cd "$ROOT"
VENV="$ROOT/.venv"
export PATH="$VENV/bin:$PATH"
JOBS="${VELOCE_JOBS:-2}"  # the CI machine has 2 cores
SECONDS=0

echo "=== C++: configure, build, ctest (build/ci) ==="
cmake -S . -B build/ci -G Ninja -DVELOCE_BUILD_TESTS=ON -DVELOCE_BUILD_PYTHON=OFF
cmake --build build/ci -j "$JOBS"
(cd build/ci && ctest --output-on-failure -j "$JOBS")
echo "=== C++ (build/ci) done at ${SECONDS} s ==="

echo "=== C++ under ASan + UBSan: configure, build, ctest (build/asan) ==="
# -O1 keeps the sanitized suite fast enough; UBSan errors abort the test (no recovery);
# benchmarks are not built (they measure speed, which sanitizers distort).
SANITIZE="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
cmake -S . -B build/asan -G Ninja -DVELOCE_BUILD_TESTS=ON -DVELOCE_BUILD_PYTHON=OFF -DVELOCE_BUILD_BENCHMARKS=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_CXX_FLAGS="$SANITIZE" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined"
cmake --build build/asan -j "$JOBS"
(
  cd build/asan
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
  export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
  ctest --output-on-failure -j "$JOBS"
)
echo "=== C++ (build/asan) done at ${SECONDS} s ==="

echo "=== Python: ruff (lint and import order) and the _core stub ==="
"$VENV/bin/ruff" check python/
bash "$ROOT/scripts/stubgen.sh" --check

echo "=== Python: pytest ==="
# From the repository root: python/veloce_rt has no _core, so the installed package is the
# one imported (python/tests has no __init__.py; pytest puts only python/tests on sys.path).
"$VENV/bin/python" -m pytest -q python/tests
echo "=== all tests passed in ${SECONDS} s ==="
