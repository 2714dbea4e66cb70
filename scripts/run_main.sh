#!/usr/bin/env bash
# The main job: set up (Debian packages, .venv, the build), then run it.
# Until the experiment issues land, the main job is the demo: the model at home and a
# brief plant simulation.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh"
cd "$ROOT"
exec "$ROOT/.venv/bin/python" -m veloce_rt.demo "$@"
