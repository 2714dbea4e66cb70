#!/usr/bin/env bash
# The main job: set up (Debian packages, .venv, the build), then run it: the paper's
# experiment end to end (veloce-rt reproduce), written to results/ (Table III, timing,
# harness run, figures, logs and report.html; docs/experiments.md). Extra arguments go to
# veloce-rt reproduce (e.g. --quick).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh"
cd "$ROOT"
exec "$ROOT/.venv/bin/veloce-rt" reproduce --out results "$@"
