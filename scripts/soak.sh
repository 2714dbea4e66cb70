#!/usr/bin/env bash
# A long soak test, outside CI: scripts/soak.sh MINUTES [OUT_DIR]
#
# For MINUTES minutes, at the same time:
#   1. the real-time harness (veloce-rt-harness, Ex-Fast NMPC-PD at 10 kHz, SCHED_FIFO when
#      the machine allows it) in back-to-back chunks of 60 s, each with its JSON report;
#   2. a Python process that runs veloce_rt.simulate (Ex-Fast NMPC-PD, 1 s of the paper's
#      scenario) over and over and samples its resident memory after every run.
# Then it reports the deadline misses, the TET tails (p99.9, max), the latency tail, the
# controller faults of both, the harness's peak RSS per chunk and the simulate process's RSS
# growth, and writes OUT_DIR/soak.json (default soak-results/). Exit 0 when there were no
# faults, no RSS growth beyond 10 MB after the warm-up and no failed run; 1 otherwise.
#
# The harness binary: $VELOCE_HARNESS, else build/{ci,dev,asan}/rt_harness/veloce-rt-harness.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
MINUTES="${1:-}"
OUT="${2:-$ROOT/soak-results}"
if ! [[ "$MINUTES" =~ ^[0-9]+([.][0-9]+)?$ ]] || [[ "$MINUTES" == 0 ]]; then
  echo "usage: scripts/soak.sh MINUTES [OUT_DIR]   (MINUTES > 0)" >&2
  exit 2
fi
HARNESS="${VELOCE_HARNESS:-}"
if [[ -z "$HARNESS" ]]; then
  for b in ci dev asan; do
    if [[ -x "$ROOT/build/$b/rt_harness/veloce-rt-harness" ]]; then HARNESS="$ROOT/build/$b/rt_harness/veloce-rt-harness"; break; fi
  done
fi
if [[ -z "$HARNESS" || ! -x "$HARNESS" ]]; then
  echo "soak: no veloce-rt-harness binary: build it (scripts/run_tests.sh) or set VELOCE_HARNESS" >&2
  exit 2
fi
PY="${VELOCE_PYTHON:-$ROOT/.venv/bin/python}"
mkdir -p "$OUT"
rm -f "$OUT"/harness_*.json "$OUT"/harness_*.time "$OUT"/simulate.json "$OUT"/soak.json
TOTAL_S="$(awk -v m="$MINUTES" 'BEGIN { printf "%d", m * 60 }')"
echo "soak: ${MINUTES} min; harness $HARNESS; results in $OUT"

# --- 2. repeated simulate, in the background ---------------------------------------------------
"$PY" - "$TOTAL_S" "$OUT/simulate.json" <<'PYEOF' &
import json, resource, sys, time
import numpy as np
import veloce_rt as vr

total_s, out = float(sys.argv[1]), sys.argv[2]
def rss_mb():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")
traj = vr.paper_scenario()
runs, faults, errors, samples = 0, 0, [], []
start = time.monotonic()
while time.monotonic() - start < total_s:
    c = vr.ExFastNmpcPd()
    r = vr.simulate(c, traj, duration=1.0)
    status = np.asarray(r.status)
    faults += int(np.count_nonzero(status == int(vr.ControllerStatus.FAULT)))
    if r.error:
        errors.append(r.error)
    runs += 1
    samples.append((round(time.monotonic() - start, 1), round(rss_mb(), 2)))
    del r, c
# The warm-up: the first quarter of the runs (the allocator reaches its high-water mark).
warm = samples[min(len(samples) - 1, max(1, len(samples) // 4))][1] if samples else float("nan")
doc = {
    "runs": runs,
    "simulated_s": runs * 1.0,
    "faults": faults,
    "errors": errors[:10],
    "rss_mb_first": samples[0][1] if samples else None,
    "rss_mb_after_warmup": warm,
    "rss_mb_last": samples[-1][1] if samples else None,
    "rss_growth_after_warmup_mb": (samples[-1][1] - warm) if samples else None,
    "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    "rss_samples": samples[:: max(1, len(samples) // 50)],
}
with open(out, "w") as f:
    json.dump(doc, f, indent=2)
PYEOF
SIM_PID=$!

# --- 1. the harness, in 60 s chunks ---------------------------------------------------------------
chunk=0
left="$TOTAL_S"
harness_failures=0
while (( left > 0 )); do
  d=$(( left < 60 ? left : 60 ))
  chunk=$((chunk + 1))
  if ! /usr/bin/time -v -o "$OUT/harness_${chunk}.time" "$HARNESS" --controller exfast --duration-s "$d" \
       --ignore-first 100 --quiet --json "$OUT/harness_${chunk}.json"; then
    harness_failures=$((harness_failures + 1))
    echo "soak: harness chunk $chunk failed" >&2
  fi
  left=$(( left - d ))
done
wait "$SIM_PID" || { echo "soak: the simulate loop failed" >&2; harness_failures=$((harness_failures + 1)); }

# --- report ------------------------------------------------------------------------------------
"$PY" - "$OUT" "$chunk" "$harness_failures" "$MINUTES" <<'PYEOF'
import glob, json, os, re, sys
out, chunks, failures, minutes = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
rows = []
for i in range(1, chunks + 1):
    p = os.path.join(out, f"harness_{i}.json")
    if not os.path.exists(p):
        continue
    r = json.load(open(p))
    rss = None
    t = os.path.join(out, f"harness_{i}.time")
    if os.path.exists(t):
        m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", open(t).read())
        rss = int(m.group(1)) / 1024.0 if m else None
    rows.append({
        "chunk": i,
        "policy": r["realtime"]["policy"],
        "cycles": r["cycles"]["executed"],
        "misses": r["deadline"]["misses"],
        "overruns": r["deadline"].get("overruns"),
        "tet_p99_9_us": r["tet_us"]["p99_9"],
        "tet_max_us": r["tet_us"]["max"],
        "latency_p99_us": r["latency_us"]["p99"],
        "latency_max_us": r["latency_us"]["max"],
        "faults": int(r["faults"]["fault_cycles"]),
        "nonfinite_torques": int(r["faults"]["nonfinite_torques"]),
        "plant_failures": int(r["faults"]["plant_failures"]),
        "peak_rss_mb": rss,
    })
sim = json.load(open(os.path.join(out, "simulate.json")))
cycles = sum(x["cycles"] for x in rows)
summary = {
    "minutes": float(minutes),
    "harness": {
        "chunks": len(rows),
        "failed_chunks": failures,
        "policy": sorted({x["policy"] for x in rows}),
        "cycles": cycles,
        "misses": sum(x["misses"] for x in rows),
        "miss_rate": (sum(x["misses"] for x in rows) / cycles) if cycles else None,
        "tet_p99_9_us_worst_chunk": max((x["tet_p99_9_us"] for x in rows), default=None),
        "tet_max_us": max((x["tet_max_us"] for x in rows), default=None),
        "latency_p99_us_worst_chunk": max((x["latency_p99_us"] for x in rows), default=None),
        "latency_max_us": max((x["latency_max_us"] for x in rows), default=None),
        "faults": sum(x["faults"] for x in rows),
        "nonfinite_torques": sum(x["nonfinite_torques"] for x in rows),
        "plant_failures": sum(x["plant_failures"] for x in rows),
        "peak_rss_mb_first_last": [rows[0]["peak_rss_mb"], rows[-1]["peak_rss_mb"]] if rows else None,
        "chunks_detail": rows,
    },
    "simulate": sim,
}
json.dump(summary, open(os.path.join(out, "soak.json"), "w"), indent=2)
h = summary["harness"]
print(f"soak: {minutes} min")
print(f"  harness: {h['chunks']} chunks ({h['failed_chunks']} failed), {h['policy']}, {h['cycles']} cycles, "
      f"{h['misses']} misses (rate {h['miss_rate']}), TET p99.9 worst chunk {h['tet_p99_9_us_worst_chunk']} us, "
      f"TET max {h['tet_max_us']} us, latency p99 worst {h['latency_p99_us_worst_chunk']} us, max {h['latency_max_us']} us, "
      f"faults {h['faults']}, peak RSS first/last chunk {h['peak_rss_mb_first_last']} MB")
print(f"  simulate: {sim['runs']} runs of 1 s, faults {sim['faults']}, errors {len(sim['errors'])}, RSS "
      f"{sim['rss_mb_first']} -> {sim['rss_mb_after_warmup']} (after warm-up) -> {sim['rss_mb_last']} MB "
      f"(growth after warm-up {sim['rss_growth_after_warmup_mb']:.2f} MB), peak {sim['peak_rss_mb']:.1f} MB")
bad = failures > 0 or h["faults"] > 0 or h["nonfinite_torques"] > 0 or h["plant_failures"] > 0 or sim["faults"] > 0 or sim["errors"] or (sim["rss_growth_after_warmup_mb"] or 0) > 10.0
print("soak: " + ("FAILED" if bad else "ok") + f"; details in {out}/soak.json")
sys.exit(1 if bad else 0)
PYEOF
