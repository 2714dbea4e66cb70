#!/usr/bin/env bash
# Every test: set up, build the C++ library and GoogleTest suite in build/ci and run it
# with ctest, then run pytest on the installed package. Exits non-zero on any failure.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh"
cd "$ROOT"
VENV="$ROOT/.venv"
export PATH="$VENV/bin:$PATH"

echo "=== C++: configure, build, ctest (build/ci) ==="
cmake -S . -B build/ci -G Ninja -DVELOCE_BUILD_TESTS=ON -DVELOCE_BUILD_PYTHON=OFF
cmake --build build/ci
(cd build/ci && ctest --output-on-failure)

echo "=== Python: pytest ==="
# From the repository root: python/veloce_rt has no _core, so the installed package is the
# one imported (python/tests has no __init__.py; pytest puts only python/tests on sys.path).
"$VENV/bin/python" -m pytest -q python/tests
