"""The time-scaling governor's margin against cycle time and tracking (docs/time_scaling.md,
"The margin"): the tuned PD + FF, Ex-Fast and Ex-Fast + FF on the fair evaluation's 5 test
robots, one pick-and-place cycle at 0.15 and 0.12 s (+-8 N m), at margins 0, 0.1, 0.25, 0.4.

    .venv/bin/python scripts/time_scaling_margin.py > margin.md
"""

from concurrent.futures import ThreadPoolExecutor

import numpy as np

from veloce_rt import fair
from veloce_rt.tuning import case_metrics, load_tuned, realistic_plant

KINDS = ("pd_ff_tuned", "exfast_tuned", "exfast_ff_tuned")
SEEDS = [fair.TEST_SEED0 + i for i in range(5)]


def main() -> None:
    specs = fair.controllers(load_tuned())
    print("| move time [s] | margin | controller | trips | path error RMS [mm] | RMSE_tra [mm] | cycle [s] | over the bound [%] | saturated [%] |")
    print("|---:|---:|---|---:|---:|---:|---:|---:|---:|")
    with ThreadPoolExecutor(2) as pool:
        for move_time in (0.15, 0.12):
            for margin in (0.0, 0.1, 0.25, 0.4):
                scenario = fair.speed_scenario(move_time, {"margin": margin})
                for kind in KINDS:
                    runs = list(pool.map(lambda s, k=kind, sc=scenario: case_metrics(specs[k], sc, realistic_plant(s)), SEEDS))
                    ok = [m for m in runs if not m["tripped"]]
                    mean = lambda key, ok=ok: float(np.mean([m[key] for m in ok])) if ok else float("nan")  # noqa: E731
                    cycle = float(np.mean([m["nominal_duration_s"] + m["time_lost_s"] for m in ok])) if ok else float("nan")
                    over = 100.0 * (cycle / runs[0]["time_optimal_duration_s"] - 1.0)
                    print(f"| {move_time:g} | {margin:g} | {specs[kind].display_label} | {len(runs) - len(ok)}/{len(runs)} | "
                          f"{mean('path_rmse_tra_mm'):.3f} | {mean('true_rmse_tra_mm'):.3f} | {cycle:.3f} | {over:.1f} | "
                          f"{100.0 * mean('saturation_share'):.1f} |")  # fmt: skip


if __name__ == "__main__":
    main()
