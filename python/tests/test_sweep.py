"""Sweeps: parameters, grids and Monte Carlo samples, and identical results for identical
seeds in this process, on a process pool and on a Dask LocalCluster."""

from __future__ import annotations

import json
import multiprocessing
from concurrent.futures import ProcessPoolExecutor

import pytest

import veloce_rt as vr
from veloce_rt import cli
from veloce_rt.config import ScenarioSpec
from veloce_rt.sweep import Axis, SweepSpec, apply_point, axis_from_toml, parse_axis, run_sweep

#: Short runs: 0.25 s of the short scenario (the descent S0 -> W1).
SCENARIO = ScenarioSpec("short", duration=0.25)


def small_spec(seed: int = 3) -> SweepSpec:
    return SweepSpec(
        [
            parse_axis("error.actuator_inertia=uniform(-0.2,0.2)"),
            parse_axis("plant.payload_mass=choice(0.0,0.1)"),
            parse_axis("candidate.lambda_=120,180"),
        ],
        samples=3,
        seed=seed,
        scenario=SCENARIO,
    )


def test_parse_axis_grid_linspace_and_distributions():
    assert parse_axis("plant.payload_mass=0,0.05,0.1").values == [0, 0.05, 0.1]
    assert parse_axis("candidate.horizon=1:4:4").values == [1, 2, 3, 4]
    assert parse_axis("candidate.lambda_=100.0:200.0:3").values == [100.0, 150.0, 200.0]
    assert parse_axis("plant.one_period_delay=false,true").values == [False, True]
    assert parse_axis("candidate.delta_max=[0.1,0.1,0.1,0.1],0.2").values == [[0.1] * 4, 0.2]
    assert parse_axis("error.plate_mass=normal(0,0.05)").distribution == ("normal", [0.0, 0.05])
    assert parse_axis("pd.kp=loguniform(1000,8000)").name == "pd.kp"
    assert axis_from_toml("plant.payload_mass", {"linspace": [0, 0.2, 3]}).values == [0.0, 0.1, 0.2]
    assert axis_from_toml("error.arm_inertia", {"uniform": [-0.1, 0.1]}).distribution == ("uniform", [-0.1, 0.1])
    for bad in ("plant.payload_mass", "x=1", "plant.payload_mass=uniform(1,0)", "plant.payload_mass=loguniform(0,1)",
                "plant.payload_mass=beta(1,2)"):  # fmt: skip
        with pytest.raises(ValueError):
            parse_axis(bad)


def test_grid_is_the_product_and_monte_carlo_follows_the_seed():
    grid = SweepSpec([parse_axis("plant.payload_mass=0,0.1"), parse_axis("candidate.horizon=1,2,3")])
    points = grid.points()
    assert len(points) == 6 and points[0] == {"plant.payload_mass": 0, "candidate.horizon": 1}
    a, b, c = small_spec(3).points(), small_spec(3).points(), small_spec(4).points()
    assert a == b and a != c
    assert all(-0.2 <= p["error.actuator_inertia"] <= 0.2 for p in a)
    assert all(p["plant.payload_mass"] in (0.0, 0.1) for p in a)
    with pytest.raises(ValueError, match="samples"):
        SweepSpec([Axis("plant.payload_mass", distribution=("uniform", [0, 1]))])
    with pytest.raises(ValueError, match="twice"):
        SweepSpec([parse_axis("plant.payload_mass=0"), parse_axis("plant.payload_mass=1")])


def test_apply_point_namespaces():
    spec = SweepSpec([parse_axis("plant.payload_mass=0")])
    ref, cand, plant, sc = apply_point(
        spec,
        {"controller.kp": 3000.0, "candidate.lambda_": 100.0, "reference.kd": 90.0, "error.actuator_inertia": 0.1,
         "robot.plate_mass": 0.3, "plant.encoder_counts_per_rev": 0, "scenario.move_time": 0.4},
    )  # fmt: skip
    assert ref.kind == "pd" and ref.settings == {"kp": 3000.0, "kd": 90.0}
    assert cand.kind == "exfast" and cand.settings == {"kp": 3000.0, "lambda_": 100.0}
    params = plant.true_params()
    assert params.actuator_inertia == pytest.approx(1.1 * vr.VeloceParams().actuator_inertia)
    assert params.plate_mass == pytest.approx(0.3)
    assert plant.options == {"encoder_counts_per_rev": 0}
    assert sc.move_time == 0.4
    assert spec.reference.settings == {}  # the spec itself is untouched


def test_identical_runs_go_once():
    spec = SweepSpec([parse_axis("candidate.lambda_=120,180,240")], scenario=SCENARIO)
    result = run_sweep(spec, None, progress=False)
    assert result["runs"] == 4  # one PD baseline, three candidates
    assert len({r["ref_rmse_tra_mm"] for r in result["rows"]}) == 1


@pytest.fixture(scope="module")
def serial_result():
    return run_sweep(small_spec(), None, progress=False)


def test_rows_have_the_values_and_the_metrics(serial_result):
    rows = serial_result["rows"]
    assert len(rows) == 3 and serial_result["runs"] == 6
    for r in rows:
        for key in ("error.actuator_inertia", "plant.payload_mass", "candidate.lambda_", "ref_rmse_tra_mm",
                    "cand_rmse_tra_mm", "improvement_tra_pct", "improvement_q_pct", "ref_error", "cand_error"):  # fmt: skip
            assert key in r
        assert r["ref_error"] == "" and r["cand_error"] == ""
        assert r["improvement_tra_pct"] == pytest.approx(100 * (r["ref_rmse_tra_mm"] - r["cand_rmse_tra_mm"]) / r["ref_rmse_tra_mm"])


def test_same_seed_same_results_on_a_process_pool(serial_result):
    with ProcessPoolExecutor(max_workers=2, mp_context=multiprocessing.get_context("spawn")) as pool:
        pooled = run_sweep(small_spec(), pool, progress=False)
    assert pooled["rows"] == serial_result["rows"]
    assert pooled["spec"] == serial_result["spec"]


def test_same_seed_same_results_on_a_dask_local_cluster(serial_result):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None, silence_logs=40
    ) as cluster, distributed.Client(cluster) as client:
        on_dask = run_sweep(small_spec(), client.get_executor(), progress=False)
    assert on_dask["rows"] == serial_result["rows"]


def test_a_different_seed_gives_different_points(serial_result):
    other = small_spec(seed=11).points()
    assert other != [{k: r[k] for k in other[0]} for r in serial_result["rows"]]


def test_sweep_command_writes_csv_json_and_plots(tmp_path, capsys):
    out = tmp_path / "sw"
    argv = ["sweep", "--param", "plant.payload_mass=0,0.1", "--scenario", "short", "--duration", "0.25",
            "--workers", "2", "--out", str(out), "--seed", "5", "--no-progress"]  # fmt: skip
    assert cli.main(argv) == 0
    assert "2 point(s)" in capsys.readouterr().out
    doc = json.loads((out / "sweep.json").read_text())
    assert doc["spec"]["seed"] == 5 and len(doc["rows"]) == 2
    header = (out / "sweep.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["point", "plant.payload_mass", "ref_rmse_tra_mm"]
    png = out / "sweep_plant.payload_mass.png"
    assert png.is_file()
    png.unlink()
    assert cli.main(["plot", str(out)]) == 0
    assert png.is_file()


def test_sweep_from_a_toml_file(tmp_path):
    p = tmp_path / "sweep.toml"
    p.write_text(
        """
seed = 2
[scenario]
preset = "short"
duration = 0.25
[sweep]
samples = 2
[sweep.params]
"error.arm_inertia" = {uniform = [-0.1, 0.1]}
[sweep.candidate]
kind = "pd_observer"
"""
    )
    out = tmp_path / "sw"
    assert cli.main(["sweep", "--config", str(p), "--workers", "1", "--out", str(out), "--no-progress"]) == 0
    doc = json.loads((out / "sweep.json").read_text())
    assert doc["spec"]["candidate"]["kind"] == "pd_observer" and doc["spec"]["samples"] == 2
    assert doc["spec"]["scenario"]["duration"] == 0.25


def test_bad_sweep_table_in_toml(tmp_path):
    p = tmp_path / "sweep.toml"
    p.write_text("[sweep]\nsamplez = 2\n")
    assert cli.main(["sweep", "--config", str(p), "--no-progress"]) == 1
