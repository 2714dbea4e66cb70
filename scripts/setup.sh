#!/usr/bin/env bash
# Installs everything veloce-rt needs on a Debian 12 machine, idempotently:
#   1. Debian packages (only those missing; apt-get needs root),
#   2. a virtual environment .venv at the repository root with the Python tools,
#   3. the package itself: pip install --no-build-isolation . (builds veloce_rt._core).
# Sourced or run by scripts/run_main.sh and scripts/run_tests.sh; safe to run again.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

APT_PACKAGES=(
  ca-certificates python3 python3-venv python3-dev g++ make git
  libeigen3-dev libnlopt-cxx-dev libgtest-dev libbenchmark-dev rt-tests valgrind libtomlplusplus-dev
)
# What the project asks for; every version, these and what they pull in, is pinned by
# scripts/constraints.txt, so a fresh machine installs what CI passed with: a new release of the
# test tools (Hypothesis, pytest), the lint or the stub generator cannot change a verdict. The
# pins written here too are the ones the checked-in _core.pyi and the lint depend on. markdown
# renders the .md tables into report.html. toppra is a test dependency (pyproject.toml's test
# extra): the independent time-optimal bound that python/tests/test_time_optimal_bound.py checks
# the time-scaling governor's against.
CONSTRAINTS="$ROOT/scripts/constraints.txt"
PIP_PACKAGES=(
  scikit-build-core 'pybind11==3.1.0' numpy pytest matplotlib tqdm cmake ninja 'dask[distributed]' tomli hypothesis optuna scipy tomli_w 'ruff==0.17.7' 'pybind11-stubgen==3.0.0' markdown toppra
)

log() { printf '[setup] %s\n' "$*"; }

# --- 1. Debian packages ---------------------------------------------------------------
missing=()
for pkg in "${APT_PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$pkg")
  fi
done
if ((${#missing[@]} > 0)); then
  log "installing Debian packages: ${missing[*]}"
  SUDO=()
  if [[ "$(id -u)" -ne 0 ]]; then SUDO=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  "${SUDO[@]}" apt-get update -q
  "${SUDO[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  log "Debian packages: all present"
fi

# --- 2. virtual environment -------------------------------------------------------------
VENV="$ROOT/.venv"
if [[ ! -x "$VENV/bin/python" ]]; then
  log "creating $VENV"
  python3 -m venv "$VENV"
fi
PY="$VENV/bin/python"
STAMP="$VENV/.veloce-pip-packages"
WANTED="${PIP_PACKAGES[*]} $(sha256sum "$CONSTRAINTS" | cut -d' ' -f1)"
if [[ ! -f "$STAMP" || "$(cat "$STAMP")" != "$WANTED" ]]; then
  log "installing Python packages into .venv (pinned by scripts/constraints.txt): ${PIP_PACKAGES[*]}"
  "$PY" -m pip install -q -c "$CONSTRAINTS" "${PIP_PACKAGES[@]}"
  printf '%s' "$WANTED" > "$STAMP"
else
  log "Python packages: installed (remove $STAMP to reinstall)"
fi

# --- 3. the package -------------------------------------------------------------------
# scikit-build-core builds incrementally in build/{wheel_tag} (pyproject.toml).
log "building and installing veloce-rt into .venv"
PATH="$VENV/bin:$PATH" "$PY" -m pip install -q --no-build-isolation -c "$CONSTRAINTS" "$ROOT"
"$PY" -c 'import veloce_rt; print("[setup] veloce_rt", veloce_rt.__version__, "ready:", veloce_rt.__file__)'
