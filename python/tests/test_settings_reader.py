"""The one settings reader (cpp/include/veloce/settings/): the spec language, the TOML tables
and the registry of controller kinds, read by the same C++ code in Python and in the harness.
Its error messages name the key as typed, in its Python spelling. (Formerly a parity test kept
a Python copy of the reader in step with the harness's; there is no copy any more.)"""

from __future__ import annotations

import json
import subprocess

import pytest

from veloce_rt import _core, config, harness

ACCEPTED = [
    "exfast", "EXFAST", " exfast ", "ex-fast", "ex_fast", "exfastnmpcpd", "ablation", "pd-observer", "pd_observer",
    "pd-ff", "pdff", "pd_feedforward", "pdfeedforward", "classical_nmpc", "exfast_ff", "nlopt", "classical", "pd",
    "pd_ff", "exfast:", "exfast:,", "exfast:horizon=5,delta_max=0.02", "exfast:lambda_=150",
    "exfast:parameterization.lambda=150", "exfast:parameterization.lambda_=150", "exfast:cost.horizon=3",
    "exfast:solver.diagonal_scaling=false", "exfast:observer=false", "exfast:nmpc=false",
    "exfast:cost={horizon=4}", "exfast:horizon=abc,horizon=5", "exfast:label=mine,horizon=2", "exfast: horizon = 2 ",
    "exfast:kp=4000", "exfast:time_budget_us=5",
    "classical:rate_limit=inf", "classical:rate_limit=0.05", "classical:algorithm=LD_MMA", "nlopt:algorithm=LN_BOBYQA",
    "pd:kp=100", "exfast:delta_max=[0.1, 0.1, 0.1, 0.1]",
]  # fmt: skip
REJECTED = [
    "mpc", "pd-feedforward", "classical-nmpc", "exfast-ff", "pd__ff", "exfast:lambda=150", "exfast:bogus=1",
    "exfast:horizon=0", "exfast:horizon=65", "exfast:horizon=2.5", "exfast:horizon=true", "exfast:horizon=",
    "exfast:=5", "exfast:horizon", "exfast:nmpc_enabled=false", "exfast:observer.enable=true", "exfast:kp=nan",
    "exfast:kp=inf", "exfast:kp=[1, 2]", "exfast:kp=abc", "exfast:delta_max=-1", "classical:rate_limit=none",
    "classical:rate_limit='inf'", "classical:algorithm=LD_FOO", "nlopt:algorithm=5", "exfast:cost={horizon=0}",
    "exfast:cost={bogus=1}", "exfast:observer=1", "pd:horizon=2", "exfast:fk_max_iterations=500",
    "exfast:kp=[4000, 4000, 4000, 4000]", "exfast:nmpc_torque_limit=inf", "pd_ff:kd=[1, 2, 3, 4]",
]  # fmt: skip


@pytest.mark.parametrize("spec", ACCEPTED)
def test_the_spec_language_accepts(spec):
    config.parse_controller(spec).build()


@pytest.mark.parametrize("spec", REJECTED)
def test_the_spec_language_rejects_with_a_one_line_value_error(spec):
    with pytest.raises(ValueError) as e:
        config.parse_controller(spec).build()
    assert "\n" not in str(e.value)


@pytest.mark.parametrize(
    "spec, message",
    [
        ("exfast:horizon=2.5", "controller exfast setting: horizon: expected a whole number, got 2.5"),
        ("exfast:cost.horizon=true", "controller exfast setting: cost.horizon: expected a whole number, got true"),
        ("exfast:lambda_=x", "controller exfast setting: lambda_: expected a number, got 'x'"),
        ("exfast:kp=[1, 2]", "controller exfast setting: kp: expected a number, got [1, 2]"),
        ("exfast:kp=inf", "kp: expected a finite number, got inf"),
        ("exfast:delta_max=[1, 2]", "delta_max: expected a number or an array of 4 numbers, got [1, 2]"),
        ("classical:rate_limit='inf'", "rate_limit: expected a number, or inf, got 'inf'"),
        ("exfast:bogus=1", "controller exfast setting: unknown name 'bogus'; valid names: period, kp, kd,"),
        ("exfast:cost={bogus=1}", "unknown name 'cost.bogus'; valid names: "),
        ("exfast:horizon", "controller exfast setting: 'horizon': expected NAME=VALUE"),
        ("exfast:horizon=", "controller exfast setting: horizon: empty value"),
        ("mpc", "controller: unknown kind 'mpc'; expected one of pd, pd_ff, exfast,"),
    ],
)
def test_an_error_names_the_key_as_typed(spec, message):
    with pytest.raises(ValueError) as e:
        config.parse_controller(spec)
    assert message in str(e.value), str(e.value)


def test_flat_keywords_paths_and_sub_tables_read_to_flat_keywords():
    read = _core.ExFastSettings.read
    assert read({"horizon": 3, "cost": {"move_weight": 0.01}, "parameterization.lambda": 120, "observer": False}) == {
        "horizon": 3, "move_weight": 0.01, "lambda_": 120, "observer": False}  # fmt: skip
    # None is inf, as for the classes.
    assert _core.ClassicalNmpcSettings.read({"rate_limit": None}) == {"rate_limit": None}
    with pytest.raises(ValueError, match=r"^exfast: horizon: expected a whole number, got 2\.5$"):
        read({"horizon": 2.5}, "exfast")


def test_the_registry_is_the_harness_and_the_pythons():
    kinds = {k["name"]: k for k in _core.controller_kinds()}
    assert list(config.CONTROLLER_KINDS) == [n for n in kinds if n != "none"]
    assert config.CONTROLLER_KINDS["pd_observer"][2] == {"nmpc": False}
    assert config.KIND_ALIASES["ablation"] == "pd_observer"
    assert harness.CONTROLLERS == tuple(kinds)
    for name in [*config.CONTROLLER_KINDS, *config.KIND_ALIASES]:
        proc = subprocess.run([str(harness.find_binary()), "--controller", name, "--dry-run"], capture_output=True,
                              text=True, timeout=60)  # fmt: skip
        assert proc.returncode == 0, proc.stderr
        assert json.loads(proc.stdout)["controller"]["kind"] == config.canonical_kind(name)


def test_the_harness_reads_specs_and_tables_with_the_same_words(tmp_path):
    def harness_error(*args: str) -> str:
        proc = subprocess.run([str(harness.find_binary()), *args, "--dry-run"], capture_output=True, text=True, timeout=60)
        assert proc.returncode == 2, proc.stdout
        return proc.stderr

    assert "--controller exfast: horizon: expected a whole number, got 2.5" in harness_error("--controller", "exfast:horizon=2.5")
    path = tmp_path / "c.toml"
    path.write_text("[controller]\nkind = 'exfast'\n[controller.cost]\nbogus = 1\n")
    assert "unknown name 'cost.bogus'" in harness_error("--config", str(path))
    with pytest.raises(ValueError, match=r"\[controller\] exfast setting: unknown name 'cost\.bogus'"):
        config.load_toml(path)


def test_the_period_of_the_loop_is_the_one_difference():
    # Python runs any T_e; the harness's controller runs at its loop's period (--period-us).
    config.parse_controller("exfast:period=2e-4").build()
    with pytest.raises(ValueError, match="differs from the loop's period"):
        harness.settings_report("exfast:period=2e-4")


def test_settings_report_returns_what_the_controller_would_run():
    report = harness.settings_report("exfast:horizon=4", {"lambda_": 120.0})
    assert report["controller"]["kind"] == "exfast"
    assert report["controller"]["settings"]["cost"]["horizon"] == 4
    assert report["controller"]["settings"]["parameterization"]["lambda"] == 120.0
    assert report["controller"]["model"]["plate_mass"] == pytest.approx(0.257)
    assert report["plant"]["options"]["period"] == pytest.approx(1e-4)
    # None is inf, as for the Python classes: no rate limit.
    classical = harness.settings_report("classical", {"rate_limit": None})
    assert classical["controller"]["settings"]["sequence"]["rate_limit"] is None  # JSON null: inf
    with pytest.raises(ValueError, match="horizon must lie in"):
        harness.settings_report("exfast", {"horizon": 0})
