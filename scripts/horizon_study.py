"""Longer horizons at the tuned point (docs/experiments.md, "Longer horizons").

The tuning searches N_p in {1, 5} with prediction steps of 1 or 10 periods. This study takes each
series' tuned Ex-Fast NMPC-PD (python/veloce_rt/tuned.toml, tuned_40nm.toml), changes only the
horizon and the prediction step (N_p in {1, 5, 10, 20} x {1, 10} periods) and scores every
variant by the tuning's own protocol: the tuning set of the series (never the test set), the
score of veloce_rt.tuning.score (1.0 = Table II's PD, lower is better), and the chatter. The
step's cost at each N_p is measured apart (bench_controllers, the harness), as speed always is.

Usage: .venv/bin/python scripts/horizon_study.py [--series 8nm|40nm] [--workers 2]
Prints a markdown table. Deterministic.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ThreadPoolExecutor

from veloce_rt import tuning
from veloce_rt.config import ControllerSpec

HORIZONS = (1, 5, 10, 20)
STEPS = (1, 10)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--series", choices=tuple(tuning.SERIES), default="8nm")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    ser = tuning.SERIES[args.series]
    tuned = tuning.load_tuned(ser.toml)
    cases = tuning.tuning_cases(ser.scenarios)
    print(f"Series {ser.name} ({ser.description}); tuning set: {len(cases)} cases; score 1.0 = Table II's PD\n")
    print("| kind | N_p | step [periods] | score | chatter [N m] | tuned |")
    print("|---|---:|---:|---:|---:|---|")
    with ThreadPoolExecutor(max_workers=args.workers) as pool:
        reference = tuning.reference_case_metrics(cases, pool, ser.torque_limit_nm)
        for kind in ("exfast", "exfast_ff"):
            base = dict(tuned[kind]["settings"])
            for n in HORIZONS:
                for step in STEPS:
                    if n == 1 and step == 10 and base.get("prediction_step_periods") != 10:
                        continue  # N_p = 1 predicts one step: its length only scales the terminal term
                    spec = ControllerSpec(kind, {**base, "horizon": n, "prediction_step_periods": step})
                    sc, chatter, _metrics = tuning.evaluate_on_cases(spec, cases, reference, pool)
                    mark = "yes" if (n, step) == (base["horizon"], base["prediction_step_periods"]) else ""
                    print(f"| {kind} | {n} | {step} | {sc:.4f} | {chatter:.3f} | {mark} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
