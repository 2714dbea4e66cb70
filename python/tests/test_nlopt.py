"""The NLopt backends through the bindings, mirroring cpp/tests/test_nlopt.cpp: algorithm names
and errors, both controllers in the closed loop, the classical NMPC's bounds and time budget,
settings objects, and the Fig. 4 comparison writing its files. No tight timing assertion."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import veloce_rt as vr
from veloce_rt import timing

PAPER_ALGORITHMS = ("LD_SLSQP", "LD_MMA", "LD_LBFGS", "LN_COBYLA", "LN_BOBYQA")


@pytest.fixture(scope="module")
def scenario():
    return vr.paper_scenario()


def test_the_paper_algorithms_are_offered():
    assert set(PAPER_ALGORITHMS) <= set(vr.nlopt_algorithms())


@pytest.mark.parametrize("cls", [vr.NloptParameterizedNmpc, vr.ClassicalNmpc, vr.NloptNmpcSettings,
                                 vr.ClassicalNmpcSettings, vr.NloptSettings])
def test_an_unknown_algorithm_is_a_value_error_listing_the_valid_ones(cls):
    with pytest.raises(ValueError) as e:
        cls(algorithm="LD_NOPE")
    message = str(e.value)
    assert "LD_NOPE" in message
    for name in PAPER_ALGORITHMS:
        assert name in message


def test_an_algorithm_must_be_a_string():
    with pytest.raises(ValueError, match="LN_BOBYQA"):
        vr.ClassicalNmpc(algorithm=3)


def test_unknown_settings_are_a_type_error_and_bad_values_a_value_error():
    with pytest.raises(TypeError, match="horizon"):
        vr.ClassicalNmpc(horizn=3)
    with pytest.raises(ValueError, match="maxeval"):
        vr.NloptParameterizedNmpc(maxeval=-1)
    with pytest.raises(ValueError, match="LD_SLSQP"):  # rate bounds over N_p > 1 need constraints
        vr.ClassicalNmpc(horizon=3, rate_limit=0.05, algorithm="LD_LBFGS")
    with pytest.raises(ValueError, match="pd_in_prediction"):
        vr.ClassicalNmpc(pd_term=False)


@pytest.mark.parametrize("algorithm", PAPER_ALGORITHMS)
@pytest.mark.parametrize("family", ["parameterized", "classical"])
def test_both_controllers_track_the_scenario(scenario, family, algorithm):
    if family == "parameterized":
        c = vr.NloptParameterizedNmpc(algorithm=algorithm)
    else:
        c = vr.ClassicalNmpc(horizon=2, algorithm=algorithm)
    assert isinstance(c, vr.Controller)
    assert c.algorithm == algorithm and algorithm in c.name
    log = vr.simulate(c, scenario, plant=None, duration=0.02)
    assert log.error == "" and log.steps == 200
    m = log.rmse()
    assert math.isfinite(m["rmse_tra_mm"]) and m["rmse_tra_mm"] < 0.5
    assert m["max_abs_torque"] <= 8.0
    assert not np.any(log.status == int(vr.ControllerStatus.FAULT))


def test_the_classical_nmpc_respects_its_bounds(scenario):
    c = vr.ClassicalNmpc(horizon=3, rate_limit=0.05)
    plant = vr.Plant()
    plant.reset(scenario.sample(0.0)["X"])
    previous = np.zeros(4)
    for k in range(100):
        torque, info = c.step(plant.q, plant.qd, scenario, k * 1e-4)
        assert info["status"] == "ok", info
        u = c.decision
        assert u.shape == (3, 4)
        assert np.all(np.abs(u) <= 1.0 + 1e-9)
        gamma = c.nmpc_torque
        assert np.all(np.abs(gamma) <= 8.0 + 1e-9)
        assert np.all(np.abs(gamma - previous) <= 0.05 + 1e-9)
        assert np.all(np.abs(np.diff(8.0 * u, axis=0)) <= 0.05 + 1e-6)
        assert np.all(np.abs(torque) <= 8.0)
        previous = gamma
        plant.step(torque)


def test_maxtime_is_honoured_with_the_time_limit_status(scenario):
    c = vr.ClassicalNmpc(horizon=20, algorithm="LN_BOBYQA", maxtime=2e-4, maxeval=0)
    q0 = scenario.sample(0.0)["q"]
    for k in range(3):
        torque, info = c.step(q0, np.zeros(4), scenario, k * 1e-4)
        assert info["status"] == "time_limit", info
        assert info["compute_us"] <= 50 * 200 + 5000  # 50x the budget + 5 ms: never a tight timing
        assert np.all(np.isfinite(torque))


def test_settings_objects_round_trip():
    s = vr.ClassicalNmpcSettings(horizon=4, algorithm="LD_MMA", rate_limit=None, move_scale=0.02)
    assert s.rate_limit == math.inf and s.algorithm == "LD_MMA"
    assert vr.ClassicalNmpcSettings(**s.to_dict()) == s
    c = vr.ClassicalNmpc(s)
    assert c.settings == s and c.decision.shape == (4, 4)
    n = vr.NloptNmpcSettings(algorithm="LN_BOBYQA", horizon=5, xtol_rel=1e-8)
    assert vr.NloptNmpcSettings(**n.to_dict()) == n
    assert vr.NloptParameterizedNmpc(n).settings.xtol_rel == 1e-8


def test_compare_writes_data_table_and_figure(tmp_path):
    data = timing.compare(tmp_path, horizons=(1, 2), algorithms=("LD_SLSQP", "LN_BOBYQA"), quick=True)
    for name in ("timing.json", "timing.md", "fig4_timing.png"):
        assert (tmp_path / name).stat().st_size > 0
    assert json.loads((tmp_path / "timing.json").read_text()) == data
    runs = data["runs"]
    assert len(runs) == 2 * (1 + 2 * 2)
    assert {r["family"] for r in runs} == {"exfast", "nlopt_parameterized", "classical"}
    for r in runs:
        assert r["error"] == ""
        assert 0 < r["compute_us"]["median"] <= r["compute_us"]["p99"] <= r["compute_us"]["max"]
        assert r["speed_ratio_median"] > 0
        assert r["shortened"] == (r["family"] != "exfast")
        assert r["cost_gap"]["samples"] == 3
    assert [s["horizon"] for s in data["summary"]] == [1, 2]
    assert "x Ex-Fast" in (tmp_path / "timing.md").read_text()
    # The loop's own states beside it: every scenario at every horizon, the replay and the loop
    # over the same recorded steps (quick: 0.05 s, one replay).
    loop = data["loop_states"]
    assert (loop["duration_s"], loop["replays"]) == timing.LOOP_STATES_QUICK
    rows = loop["rows"]
    assert [(r["scenario"], r["horizon"]) for r in rows] == [
        (s, n) for s in ("paper", "fast_pick_and_place", "realistic") for n in (1, 2)
    ]
    for r in rows:
        assert not r["tripped"]
        assert r["closed_loop_us"]["count"] == r["replay_us"]["count"] == 500
        for q in (r["closed_loop_us"], r["replay_us"]):  # ordered quantiles, no speed bound
            assert 0 < q["median"] <= q["p99"] <= q["p99_9"] <= q["max"]
    assert "## The loop's own states" in (tmp_path / "timing.md").read_text()


def test_loop_state_timing_replays_every_recorded_step_and_refuses_bad_arguments():
    rows = vr.loop_state_timing(scenarios=["realistic"], horizons=[1], duration=0.01, replays=3)
    assert len(rows) == 1 and rows[0]["scenario"] == "realistic" and rows[0]["replays"] == 3
    assert (rows[0]["closed_loop_us"]["count"], rows[0]["replay_us"]["count"]) == (100, 300)
    with pytest.raises(ValueError, match="valid: paper, fast_pick_and_place, realistic"):
        vr.loop_state_timing(scenarios=["bogus"])
    with pytest.raises(ValueError, match="replays"):
        vr.loop_state_timing(scenarios=["paper"], horizons=[1], duration=0.01, replays=0)
    with pytest.raises(ValueError, match="duration"):
        vr.loop_state_timing(scenarios=["paper"], horizons=[1], duration=-1.0)


def test_veloce_rt_timing_is_the_comparison_on_the_command_line(tmp_path, capsys):
    from veloce_rt import cli

    argv = ["timing", "--out", str(tmp_path), "--quick", "--horizons", "1", "--algorithms", "LD_SLSQP", "--no-classical"]
    assert cli.main(argv) == 0
    data = json.loads((tmp_path / "timing.json").read_text())
    assert {(r["family"], r["solver"]) for r in data["runs"]} == {("exfast", "fast_gradient"), ("nlopt_parameterized", "LD_SLSQP")}
    assert (tmp_path / "fig4_timing.png").stat().st_size > 0
    printed = capsys.readouterr().out
    assert "x Ex-Fast" in printed and "## The loop's own states" in printed
    assert cli.main(["timing", "--out", str(tmp_path), "--quick", "--horizons", "1", "--algorithms", "LD_SLSQP",
                     "--no-classical", "--no-parameterized", "--no-loop-states"]) == 0  # fmt: skip
    assert "loop_states" not in json.loads((tmp_path / "timing.json").read_text())
    assert cli.main(["timing", "--out", str(tmp_path), "--quick", "--algorithms", "bogus"]) == cli.EXIT_ERROR


def test_compare_rejects_an_unknown_algorithm(tmp_path):
    with pytest.raises(ValueError, match="LN_COBYLA"):
        timing.compare(tmp_path, algorithms=("LD_SLSQP", "bogus"), quick=True)
