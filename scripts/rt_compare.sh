#!/usr/bin/env bash
# The real-time benchmark of issue 5 (docs/harness.md): for the same duration, back to back,
#   1. veloce-rt-harness --controller none    (baseline: the OS floor of the loop)
#   2. veloce-rt-harness --controller exfast  (the Ex-Fast NMPC-PD against the plant)
#   3. cyclictest -m -p 80 -i 100 -h 400 -D <duration> -q   (Debian rt-tests)
# then prints them side by side and checks the issue's two targets: the controller's
# deadline-miss rate at most 1.2x the baseline's, and its TET p99.9 <= 10 us.
#
# usage: scripts/rt_compare.sh [DURATION_S]          (default 60; run as root for SCHED_FIFO)
#        scripts/rt_compare.sh --report DIR          (only re-print the table of an earlier run)
# environment: CONTROLLER (exfast), PRIORITY (80), PERIOD_US (100), CPU (unset: no affinity),
#   OUT (results/rt_compare-<UTC time>), VELOCE_RT_HARNESS (the binary; default: build/harness,
#   built there if missing).
# Outputs in $OUT: baseline.json/.txt, controller.json/.txt, cyclictest.txt, compare.md/.json.
# Exit status: 0 when both targets hold, 1 when one does not, 2 when a run failed.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
REPORT_ONLY=0
if [[ "${1:-}" == "--report" ]]; then
  [[ -d "${2:-}" ]] || { echo "rt_compare.sh: error: --report needs the directory of an earlier run" >&2; exit 2; }
  REPORT_ONLY=1
  OUT="$(cd "$2" && pwd)"
  set -- 60
fi
DURATION="${1:-60}"
CONTROLLER="${CONTROLLER:-exfast}"
PRIORITY="${PRIORITY:-80}"
PERIOD_US="${PERIOD_US:-100}"
CPU="${CPU:-}"
OUT="${OUT:-$ROOT/results/rt_compare-$(date -u +%Y%m%dT%H%M%SZ)}"
PYTHON="${PYTHON:-$(command -v python3)}"

log() { printf '[rt_compare] %s\n' "$*" >&2; }

if ! [[ "$DURATION" =~ ^[0-9]+([.][0-9]+)?$ ]]; then
  echo "rt_compare.sh: error: DURATION_S must be a positive number of seconds, got '$DURATION'" >&2
  exit 2
fi

HARNESS="${VELOCE_RT_HARNESS:-$ROOT/build/harness/rt_harness/veloce-rt-harness}"
status=0
if ((REPORT_ONLY == 0)); then
if [[ ! -x "$HARNESS" ]]; then
  log "building $HARNESS"
  cmake -S "$ROOT" -B "$ROOT/build/harness" -G Ninja >/dev/null
  cmake --build "$ROOT/build/harness" -j2 --target veloce-rt-harness >/dev/null
fi
if ! command -v cyclictest >/dev/null; then
  echo "rt_compare.sh: error: cyclictest not found (Debian package rt-tests)" >&2
  exit 2
fi
if [[ "$(id -u)" -ne 0 ]]; then
  log "WARNING: not root: SCHED_FIFO and mlockall will likely be refused; the figures are SCHED_OTHER ones"
fi

mkdir -p "$OUT"
AFFINITY=()
CT_AFFINITY=()
if [[ -n "$CPU" ]]; then
  AFFINITY=(--cpu "$CPU")
  CT_AFFINITY=(-a "$CPU")
fi

run_harness() {  # name controller
  local name="$1" controller="$2"
  local cmd=("$HARNESS" --controller "$controller" --duration-s "$DURATION" --period-us "$PERIOD_US"
             --priority "$PRIORITY" "${AFFINITY[@]}" --json "$OUT/$name.json")
  log "$name: $(cat /proc/loadavg | cut -d' ' -f1-3) load; ${cmd[*]}"
  printf '%s\n' "${cmd[*]}" > "$OUT/$name.cmd"
  cut -d' ' -f1-3 /proc/loadavg > "$OUT/$name.load"
  "${cmd[@]}" > "$OUT/$name.txt" 2> "$OUT/$name.err" || { cat "$OUT/$name.err" >&2; return 1; }
}

run_harness baseline none || status=2
run_harness controller "$CONTROLLER" || status=2
CT=(cyclictest -m -p "$PRIORITY" -i "$PERIOD_US" -h 400 -D "$DURATION" -q "${CT_AFFINITY[@]}")
log "cyclictest: $(cut -d' ' -f1-3 /proc/loadavg) load; ${CT[*]}"
printf '%s\n' "${CT[*]}" > "$OUT/cyclictest.cmd"
cut -d' ' -f1-3 /proc/loadavg > "$OUT/cyclictest.load"
"${CT[@]}" > "$OUT/cyclictest.txt" 2> "$OUT/cyclictest.err" || { cat "$OUT/cyclictest.err" >&2; status=2; }
fi  # REPORT_ONLY

"$PYTHON" - "$OUT" "$PERIOD_US" <<'PY' || status=$((status > 0 ? status : $?))
import json, math, re, sys
from pathlib import Path

out, period = Path(sys.argv[1]), float(sys.argv[2])

def load(name):
    try:
        return json.loads((out / f"{name}.json").read_text())
    except (OSError, ValueError):
        return None

def cyclictest():
    """Latency figures of cyclictest -h: from its histogram (1 us bins) and summary lines."""
    try:
        text = (out / "cyclictest.txt").read_text()
    except OSError:
        return None
    bins = {}
    for line in text.splitlines():
        m = re.match(r"^(\d+)\s+(\d+)\s*$", line)
        if m:
            bins[int(m.group(1))] = int(m.group(2))
    field = lambda name: int(m.group(1)) if (m := re.search(rf"# {name}:\s*(\d+)", text)) else None
    # "# Total" counts the samples in the bins only; the overflows come on top.
    overflow = field("Histogram Overflows") or 0
    total = sum(bins.values()) + overflow
    if not bins or not total:
        return None
    def pct(p):  # nearest rank; a rank in the overflow is reported as "> last bin"
        rank, seen = math.ceil(p / 100 * total), 0
        for b in sorted(bins):
            seen += bins[b]
            if seen >= rank:
                return float(b)
        return f"> {max(bins)}"
    late = sum(c for b, c in bins.items() if b >= period) + overflow  # latency >= period
    return {"cycles": total, "min": field("Min Latencies"), "mean": field("Avg Latencies"), "p50": pct(50),
            "p99": pct(99), "p99_9": pct(99.9), "p99_99": pct(99.99), "max": field("Max Latencies"),
            "late": late, "late_rate": late / total, "overflow": overflow}

base, ctrl, ct = load("baseline"), load("controller"), cyclictest()

def get(report, *path):
    try:
        for p in path:
            report = report[p]
        return report
    except (TypeError, KeyError):
        return None

def fmt(v):
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.3g}" if abs(v) < 1e-2 and v != 0 else f"{v:.2f}"
    return str(v)

rows = [
    ("scheduling", [f"{get(r, 'realtime', 'policy')} {get(r, 'realtime', 'priority')}" if r else None for r in (base, ctrl)] + ["SCHED_FIFO (-p)"]),
    ("memory locked", [get(base, "realtime", "mlockall", "ok"), get(ctrl, "realtime", "mlockall", "ok"), "yes (-m)"]),
    ("cycles", [get(base, "cycles", "executed"), get(ctrl, "cycles", "executed"), get(ct, "cycles")]),
    ("load before (1/5/15 min)", [(out / f"{n}.load").read_text().strip() if (out / f"{n}.load").exists() else None
                                  for n in ("baseline", "controller", "cyclictest")]),
]
for q in ("min", "mean", "p50", "p99", "p99_9", "p99_99", "max"):
    rows.append((f"latency {q} [us]", [get(base, "latency_us", q), get(ctrl, "latency_us", q), get(ct, q)]))
for q in ("p50", "p99", "p99_9", "max"):
    rows.append((f"TET {q} [us]", [get(base, "tet_us", q), get(ctrl, "tet_us", q), None]))
for q in ("p50", "p99_9", "max"):
    rows.append((f"plant {q} [us]", [get(base, "plant_us", q), get(ctrl, "plant_us", q), None]))
for q in ("p99", "p99_9", "max"):
    rows.append((f"response {q} [us]", [get(base, "response_us", q), get(ctrl, "response_us", q), None]))
rows += [
    ("deadline misses", [get(base, "deadline", "misses"), get(ctrl, "deadline", "misses"), get(ct, "late")]),
    ("miss rate", [get(base, "deadline", "miss_rate"), get(ctrl, "deadline", "miss_rate"), get(ct, "late_rate")]),
    ("longest miss run", [get(base, "deadline", "longest_miss_run"), get(ctrl, "deadline", "longest_miss_run"), None]),
    ("overruns", [get(base, "deadline", "overruns"), get(ctrl, "deadline", "overruns"), None]),
    ("skipped periods", [get(base, "deadline", "skipped_periods"), get(ctrl, "deadline", "skipped_periods"), None]),
    ("histogram overflow (>= 400 us)", [get(base, "histogram", "overflow"), get(ctrl, "histogram", "overflow"), get(ct, "overflow")]),
    ("CPU TET/period mean", [get(base, "cpu", "utilisation_mean"), get(ctrl, "cpu", "utilisation_mean"), None]),
    ("minor/major faults", [f"{get(r, 'rusage', 'minor_faults')}/{get(r, 'rusage', 'major_faults')}" if r else None for r in (base, ctrl)] + [None]),
    ("invol. context switches", [get(base, "rusage", "involuntary_context_switches"), get(ctrl, "rusage", "involuntary_context_switches"), None]),
]

name = get(ctrl, "controller", "name") or "controller"
lines = [f"| | baseline (none) | {name} | cyclictest |", "|---|---:|---:|---:|"]
lines += [f"| {label} | " + " | ".join(fmt(v) for v in vals) + " |" for label, vals in rows]

verdict, code = [], 0
b_rate, c_rate, tet = get(base, "deadline", "miss_rate"), get(ctrl, "deadline", "miss_rate"), get(ctrl, "tet_us", "p99_9")
if b_rate is None or c_rate is None or tet is None:
    verdict.append("a harness run failed: no verdict")
    code = 2
else:
    if b_rate > 0:
        ratio = c_rate / b_rate
        ok = ratio <= 1.2
        verdict.append(f"miss rate {name} / baseline = {c_rate:.3g} / {b_rate:.3g} = {ratio:.2f} (target <= 1.2): {'PASS' if ok else 'FAIL'}")
    else:
        ok = c_rate == 0
        verdict.append(f"miss rate {name} {c_rate:.3g}, baseline 0 (target <= 1.2x): {'PASS' if ok else 'FAIL'}")
    code |= 0 if ok else 1
    ok = tet <= 10.0
    verdict.append(f"TET p99.9 of {name} = {tet:.2f} us (target <= 10 us): {'PASS' if ok else 'FAIL'}")
    code |= 0 if ok else 1
    sys_info = get(ctrl, "system") or {}
    verdict.append(f"machine: {sys_info.get('cpu_model')}, {sys_info.get('online_cpus')} CPUs"
                   f"{' (virtual machine)' if sys_info.get('hypervisor') else ''}, kernel {get(sys_info, 'kernel', 'release')} "
                   f"{sys_info.get('preemption_model')}, clocksource {sys_info.get('clocksource')}")

text = "\n".join(lines + [""] + [f"- {v}" for v in verdict]) + "\n"
(out / "compare.md").write_text(text)
(out / "compare.json").write_text(json.dumps({"rows": {label: vals for label, vals in rows}, "verdict": verdict, "cyclictest": ct}, indent=2) + "\n")
print(text)
print(f"(all outputs in {out})")
sys.exit(code)
PY
exit "$status"
