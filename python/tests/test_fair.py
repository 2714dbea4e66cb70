"""The tuning protocol and the fair evaluation (veloce_rt.tuning, veloce_rt.fair)."""


import numpy as np
import pytest
from scipy import stats

import veloce_rt as vr
from veloce_rt import fair, tuning
from veloce_rt.config import ScenarioSpec

TINY = (ScenarioSpec("short", duration=0.3),)


def _trial(n, score, chatter, tripped=False):
    return tuning.Trial(n, {"kp": float(n)}, score, chatter, tripped)


def test_selection_takes_the_best_score_within_the_budget():
    trials = [_trial(0, 0.2, 2.0), _trial(1, 0.5, 0.4), _trial(2, 0.3, 0.5), _trial(3, 0.1, 0.1, tripped=True)]
    assert tuning.select(trials, 0.5) == (2, True)
    assert tuning.select(trials, 0.45) == (1, True)
    # nothing within the budget: the smoothest untripped trial, flagged
    assert tuning.select(trials, 0.05) == (1, False)
    with pytest.raises(ValueError, match="tripped"):
        tuning.select([_trial(0, 0.1, 0.1, tripped=True)], 1.0)


def test_score_is_relative_to_the_reference_and_penalizes_trips():
    ref = {k: 2.0 for k in tuning.SCORE_METRICS}
    m = {k: 1.0 for k in tuning.SCORE_METRICS} | {"tripped": False}
    assert tuning.score(m, ref) == pytest.approx(0.5)
    assert tuning.score(m | {"tripped": True}, ref) == tuning.TRIP_SCORE


@pytest.mark.parametrize("kind", ["pd", "exfast"])
def test_tune_is_deterministic_for_a_seed(kind):
    a = tuning.tune(kind, trials=3, seed=7, scenarios=TINY, plant_seeds=(1,), progress=False)
    b = tuning.tune(kind, trials=3, seed=7, scenarios=TINY, plant_seeds=(1,), progress=False)
    assert [t.settings for t in a.trials] == [t.settings for t in b.trials]
    assert [t.score for t in a.trials] == [t.score for t in b.trials]
    assert a.selected == b.selected
    c = tuning.tune(kind, trials=3, seed=8, scenarios=TINY, plant_seeds=(1,), progress=False)
    assert [t.settings for t in a.trials] != [t.settings for t in c.trials]
    # every searched dimension stays inside its range
    for t in a.trials:
        for d in tuning.SEARCH_SPACES[kind]:
            v = t.settings[d.name]
            v = v[0] if isinstance(v, list) else v
            assert v in d.choices if d.choices else d.low <= v <= d.high


def test_the_front_is_the_non_dominated_trials_that_neither_tripped_nor_faulted():
    """TuneResult.pareto (Optuna's best_trials) against a brute-force dominance check."""
    r = tuning.tune("pd", trials=6, seed=5, scenarios=TINY, plant_seeds=(1,), progress=False)
    ok = [t for t in r.trials if not t.failed]

    def dominated(a):
        return any(b.score <= a.score and b.chatter_nm <= a.chatter_nm and (b.score, b.chatter_nm) != (a.score, a.chatter_nm) for b in r.trials)

    expected = sorted((t.number for t in ok if not dominated(t)), key=lambda n: (r.trials[n].chatter_nm, r.trials[n].score))
    assert r.pareto == expected
    assert r.pareto and [r.trials[n].chatter_nm for n in r.pareto] == sorted(r.trials[n].chatter_nm for n in r.pareto)


def test_the_convergence_record_is_written_and_deterministic_for_a_seed(tmp_path):
    runs = [tuning.tune("pd", trials=4, seed=3, scenarios=TINY, plant_seeds=(1,), progress=False) for _ in range(2)]
    docs = [tuning.to_toml_dict({"pd": r}) for r in runs]
    conv = docs[0]["pd"]["convergence"]
    assert conv == docs[1]["pd"]["convergence"]
    assert len(conv["best_within_budget"]) == 4
    finite = [b for b in conv["best_within_budget"] if b == b]
    assert finite == sorted(finite, reverse=True)  # the best so far never gets worse
    assert 0 <= conv["trials_needed"] <= 4
    path = tuning.write_toml({"pd": runs[0]}, tmp_path / "t.toml", "test")
    assert "[pd.convergence]" in path.read_text()


def test_convergence_flattens_only_without_late_improvement():
    flat = tuning.convergence([3.0, 2.0, 1.0, 1.0, 1.0, 1.0], [0.1] * 6, [False] * 6, 0.5)
    assert flat["flattened"] and flat["trials_needed"] == 3
    late = tuning.convergence([3.0, 3.0, 3.0, 3.0, 3.0, 1.0], [0.1] * 6, [False] * 6, 0.5)
    assert not late["flattened"] and late["trials_needed"] == 6
    none = tuning.convergence([1.0, 1.0], [0.9, 0.9], [False, False], 0.5)  # nothing within the budget
    assert none["trials_needed"] == 0 and not none["flattened"]


def test_the_ablation_runs_every_variant_for_both_kinds():
    from veloce_rt import ablation

    table = ablation.evaluate(tuning.load_tuned(), move_time=0.4, seeds=1)
    assert set(table["rows"]) == set(ablation.KINDS)
    for kind, rows in table["rows"].items():
        assert [n for n, _, _ in ablation.variants_of(kind)] == list(rows)
        assert rows["as tuned"]["change_pct"]["true_rmse_tra_mm"]["mean"] == 0.0
        assert all(r["true_rmse_tra_mm"]["mean"] > 0 for r in rows.values())
    assert "robot: rigid arms" in ablation.markdown(table)
    # the drive-model rows are the Ex-Fast's alone (PD + feedforward has no observer)
    assert "observer: drive model" in table["rows"]["exfast"] and "observer: drive model" not in table["rows"]["pd_ff"]
    assert [n for n, _, _ in ablation.variants_of("exfast")] == [n for n, _, _ in ablation.VARIANTS]


def test_a_series_fixes_its_torque_limit_in_every_trial_and_in_the_reference():
    ser = tuning.SERIES["40nm"]
    assert ser.fixed_settings("pd") == {"torque_limit": 40.0}
    assert ser.fixed_settings("exfast") == {"torque_limit": 40.0, "nmpc_torque_limit": 40.0}
    assert tuning.SERIES["8nm"].fixed_settings("exfast") == {}
    r = tuning.tune("exfast", trials=2, seed=0, scenarios=TINY, plant_seeds=(1,), progress=False, fixed=ser.fixed_settings("exfast"))
    for t in r.trials:
        assert t.settings["torque_limit"] == 40.0 and t.settings["nmpc_torque_limit"] == 40.0
    doc = tuning.to_toml_dict({"exfast": r}, "test", "40nm")
    assert doc["protocol"]["series"] == "40nm" and doc["protocol"]["torque_limit_nm"] == 40.0
    assert doc["protocol"]["tuning_scenarios"] == [s.describe() for s in tuning.FAST_TUNING_SCENARIOS]
    with pytest.raises(ValueError, match="series"):
        tuning.tune_all(("pd",), trials=1, series="20nm", progress=False)


def test_the_shipped_fast_series_is_tuned_at_its_limit():
    data = tuning.load_tuned(tuning.TUNED_40NM_TOML)
    assert data["protocol"]["series"] == "40nm" and data["protocol"]["trials"] >= 100
    for k in tuning.TUNED_KINDS:
        assert data[k]["settings"]["torque_limit"] == 40.0
        tuning.tuned_spec(k, data).build()
        assert data[k]["convergence"]["flattened"]


def test_tune_rejects_bad_arguments():
    with pytest.raises(ValueError, match="kind"):
        tuning.tune("lqr")
    with pytest.raises(ValueError, match="trials"):
        tuning.tune("pd", trials=0)
    with pytest.raises(ValueError, match="seed"):
        tuning.tune("pd", seed=-1)
    with pytest.raises(ValueError, match="chatter_budget_nm"):
        tuning.tune("pd", chatter_budget_nm=float("nan"))


def test_toml_round_trip(tmp_path):
    results = {k: tuning.tune(k, trials=2, seed=0, scenarios=TINY, plant_seeds=(1,), progress=False) for k in tuning.TUNED_KINDS}
    path = tuning.write_toml(results, tmp_path / "tuned.toml", "veloce-rt tune --test")
    text = path.read_text()
    assert "# Generated by: veloce-rt tune --test" in text
    data = tuning.load_tuned(path)
    for k in tuning.TUNED_KINDS:
        assert data[k]["settings"] == results[k].settings
        spec = tuning.tuned_spec(k, data)
        spec.build()
    with pytest.raises(ValueError, match="no \\[pd_ff.settings\\]"):
        bad = tmp_path / "bad.toml"
        bad.write_text("[pd.settings]\nkp = 1.0\n")
        tuning.load_tuned(bad)


def test_the_shipped_tuned_settings_load_and_build():
    data = tuning.load_tuned()
    assert data["protocol"]["trials"] >= 40
    for k in tuning.TUNED_KINDS:
        tuning.tuned_spec(k, data).build()
        assert len(data[k]["front"]["score"]) >= 1


def test_mean_ci_is_the_student_t_interval():
    v = [1.0, 2.0, 4.0, 3.5]
    c = fair.mean_ci(v)
    half = stats.t.ppf(0.975, 3) * np.std(v, ddof=1) / 2.0
    assert c["mean"] == pytest.approx(np.mean(v))
    assert c["hi"] - c["mean"] == pytest.approx(half)
    assert fair.mean_ci([1.0])["lo"] is None
    assert fair.mean_ci([])["mean"] is None


def test_paired_improvement_leaves_out_tripped_pairs():
    cand = [{"m": 1.0, "tripped": False}, {"m": 1.0, "tripped": True}, {"m": 3.0, "tripped": False}]
    base = [{"m": 2.0, "tripped": False}, {"m": 2.0, "tripped": False}, {"m": 4.0, "tripped": False}]
    c = fair.paired_improvement(cand, base, "m")
    assert c["n"] == 2
    assert c["mean"] == pytest.approx((50.0 + 25.0) / 2)


def test_fair_evaluation_on_a_tiny_test_set(tmp_path):
    tuned = tuning.load_tuned()
    test = fair.TestSet(mc_seeds=2, mc_scenario=ScenarioSpec("short", duration=0.3), speed_move_times=(0.4,), speed_seeds=1,
                        contour_seeds=1, fast_move_times=(0.12,))  # fmt: skip
    table = fair.evaluate(tuned, test, progress=False)
    mc = table["monte_carlo"]["summary"]
    assert set(mc["controllers"]) == set(fair.controllers(tuned))
    assert mc["controllers"]["exfast_tuned"]["runs"] == 2
    assert set(mc["improvement_pct"]) == set(fair.CANDIDATES)
    for cand in fair.CANDIDATES:
        assert set(mc["improvement_pct"][cand]) == set(fair.BASELINES)
        assert set(table["verdict"][cand]) == set(fair.GOALS) | {"no_extra_trips"}
    assert table["speed"][0]["peak_acceleration_g"] > 0
    md = fair.markdown(table)
    assert "Monte Carlo over model error" in md and "Verdict" in md
    # the floor, the equal-chatter comparison and the verdict per speed (reproduce --quick runs this path)
    for c in mc["controllers"].values():
        assert c["floor_rmse_tra_mm"]["mean"] > 0 and c["above_floor_rmse_tra_mm"]["mean"] > 0
    assert set(mc["equal_chatter"]) == {f"{c}:{b}" for c, b in fair.EQUAL_CHATTER_PAIRS if c in mc["controllers"] and b in mc["controllers"]}
    assert "exfast_tuned:pd_ff_eq" in mc["equal_chatter"]
    assert [r["move_time_s"] for r in table["speed_verdict"]] == [0.4]
    assert "## The floor" in md and "## At equal chatter" in md and "## Verdict per speed" in md
    # the series with the drives' real torque, from its own tuned file
    fs = table["fast_series"]
    assert fs["torque_limit_nm"] == 40.0 and [s["move_time_s"] for s in fs["speed"]] == [0.12]
    assert set(fs["speed"][0]["summary"]["controllers"]) == set(fair.FAST_SERIES_CONTROLLERS)
    for st in fs["settings"].values():
        assert st["torque_limit"] == 40.0
    assert "## Speed with the drives' real torque" in md
    paths = fair.write(tmp_path, table, tuned)
    assert all(p.exists() and p.stat().st_size > 1000 for p in paths)
    assert (tmp_path / "fair_table.md").read_text() == md


@pytest.mark.parametrize("kind", tuning.TUNED_KINDS)
def test_every_search_starts_from_the_default_setting(kind):
    r = tuning.tune(kind, trials=1, seed=0, scenarios=TINY, plant_seeds=(1,), progress=False)
    point = tuning.default_point(kind)
    got = {k: (v[0] if isinstance(v, list) else v) for k, v in r.trials[0].settings.items()}
    assert got == pytest.approx(point)
    if kind in ("pd", "pd_ff"):
        assert {k: point[k] for k in ("kp", "kd")} == {"kp": 4000.0, "kd": 110.0}
    else:  # Table II's preview: one step of one period
        assert point["horizon"] == 1 and point["prediction_step_periods"] == 1
    if kind != "pd":  # the deflection compensation is searched, and starts off (a rigid robot)
        assert point["structural_mode_hz"] == 0


def test_tune_is_exported_at_the_package_level():
    assert vr.tune is tuning.tune


def test_cli_simulates_on_the_realistic_robot_and_the_generated_scenarios():
    from veloce_rt import cli

    assert cli.main(["simulate", "--controller", "exfast_ff", "--scenario", "pick_and_place", "--move-time", "0.3",
                     "--duration", "0.2", "--realistic", "--plant-seed", "3", "--no-progress"]) == 0  # fmt: skip
    args = cli.build_parser().parse_args(["simulate", "--realistic", "--plant-seed", "3", "--scenario", "contour"])
    cfg = cli.experiment_config(args, "paper")
    assert cfg.plant.realistic and cfg.plant.seed == 3
    assert cfg.scenario.preset == "contour"
    assert cfg.plant.describe().startswith("realistic robot (seed 3)")


def test_the_polish_tries_every_other_categorical_choice_at_the_selected_point():
    r = tuning.tune("pd_ff", trials=2, seed=0, scenarios=TINY, plant_seeds=(1,), progress=False)
    searched, polished = r.trials[:2], r.trials[2:]
    assert polished, "pd_ff has a categorical dimension (structural_mode_hz): the polish must try its other choice"
    first = polished[0].settings
    at = next(t.settings for t in searched if (t.settings["kp"], t.settings["kd"]) == (first["kp"], first["kd"]))
    assert first["structural_mode_hz"] != at["structural_mode_hz"]
    assert tuning.to_toml_dict({"pd_ff": r})["pd_ff"]["polish_trials"] == len(polished)
    # the PD has no categorical dimension: no extra trial
    assert len(tuning.tune("pd", trials=2, seed=0, scenarios=TINY, plant_seeds=(1,), progress=False).trials) == 2


def test_a_search_also_starts_from_a_former_best_and_update_keeps_the_other_kinds(tmp_path):
    start = {"kp": 2000.0, "kd": 5.0}
    r = tuning.tune("pd", trials=2, seed=0, scenarios=TINY, plant_seeds=(1,), progress=False, starts=[start])
    assert r.trials[1].settings == pytest.approx(start)
    path = tmp_path / "t.toml"
    shipped = tuning.load_tuned()
    path.write_text(tuning.TUNED_TOML.read_text())
    tuning.write_toml({"pd": r}, path, "veloce-rt tune --kind pd --update", update=True)
    back = tuning.load_tuned(path)
    assert back["pd"]["trials"] == 2
    for kept in ("pd_ff", "exfast", "exfast_ff"):  # (their curves hold NaN, which compares unequal)
        assert back[kept]["settings"] == shipped[kept]["settings"] and back[kept]["score"] == shipped[kept]["score"]
    assert back["protocol"]["command"] == shipped["protocol"]["command"]
    assert back["protocol"]["updates"][-1] == "veloce-rt tune --kind pd --update"
    with pytest.raises(ValueError, match="another protocol"):
        tuning.write_toml({"pd": r}, path, "x", series="40nm", update=True)


def test_a_tuned_point_is_evaluated_with_the_box_qp_method_it_was_tuned_with(tmp_path):
    """The shipped files predate the box QP's active-set phase (no record): their Ex-Fast points,
    and the fronts' points, run with the fast gradient method alone, as their trials did; a new
    tuning records the library's default, and an --update across the change is refused."""
    for path in (tuning.TUNED_TOML, tuning.TUNED_40NM_TOML):
        tuned = tuning.load_tuned(path)
        assert "active_set_solves" not in tuned["protocol"]
        for kind in ("exfast", "exfast_ff"):
            assert tuning.tuned_spec(kind, tuned).settings["active_set_solves"] == 0
            assert tuning.tuned_spec(kind, tuned, unconstrained=True).settings["active_set_solves"] == 0
        assert "active_set_solves" not in tuning.tuned_spec("pd_ff", tuned).settings
        specs = fair.controllers(tuned)
        assert specs["exfast_low"].settings["active_set_solves"] == 0
        assert "active_set_solves" not in specs["exfast"].settings  # Table II's: the library's default
    default = vr.ExFastNmpcPd().settings.solver.active_set_solves
    assert default > 0
    r = tuning.tune("exfast", trials=1, seed=0, scenarios=TINY, plant_seeds=(1,), progress=False)
    doc = tuning.to_toml_dict({"exfast": r})
    assert doc["protocol"]["active_set_solves"] == default
    assert tuning.tuned_spec("exfast", doc).settings["active_set_solves"] == default
    path = tmp_path / "t.toml"
    path.write_text(tuning.TUNED_TOML.read_text())
    with pytest.raises(ValueError, match="active_set_solves"):
        tuning.write_toml({"exfast": r}, path, "x", update=True)
