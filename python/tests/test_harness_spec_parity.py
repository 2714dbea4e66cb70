"""One spec language: the harness binary accepts exactly the controller specs and [controller]
tables the Python CLI accepts (veloce_rt.config parse_controller / load_toml, then building the
controller), and rejects the rest. The binary is asked with --dry-run: it builds the controller
and the plant from its options, prints their settings and runs nothing."""

from __future__ import annotations

import json
import subprocess

import pytest

from veloce_rt import config, harness

SPECS = [
    # accepted by both
    "exfast", "EXFAST", " exfast ", "ex-fast", "ex_fast", "exfastnmpcpd", "ablation", "pd-observer", "pd_observer",
    "pd-ff", "pdff", "pd_feedforward", "pdfeedforward", "classical_nmpc", "exfast_ff", "nlopt", "classical", "pd",
    "pd_ff", "exfast:", "exfast:,", "exfast:horizon=5,delta_max=0.02", "exfast:lambda_=150",
    "exfast:parameterization.lambda=150", "exfast:parameterization.lambda_=150", "exfast:cost.horizon=3",
    "exfast:solver.diagonal_scaling=false", "exfast:observer=false", "exfast:nmpc=false",
    "exfast:cost={horizon=4}", "exfast:horizon=abc,horizon=5", "exfast:label=mine,horizon=2", "exfast: horizon = 2 ",
    "exfast:kp=4000", "exfast:kp=[4000, 4000, 4000, 4000]", "exfast:time_budget_us=5", "exfast:nmpc_torque_limit=inf",
    "classical:rate_limit=inf", "classical:rate_limit=0.05", "classical:algorithm=LD_MMA", "nlopt:algorithm=LN_BOBYQA",
    "pd:kp=100", "pd_ff:kd=[1, 2, 3, 4]",
    # rejected by both
    "mpc", "pd-feedforward", "classical-nmpc", "exfast-ff", "pd__ff", "exfast:lambda=150", "exfast:bogus=1",
    "exfast:horizon=0", "exfast:horizon=65", "exfast:horizon=2.5", "exfast:horizon=true", "exfast:horizon=",
    "exfast:=5", "exfast:horizon", "exfast:nmpc_enabled=false", "exfast:observer.enable=true", "exfast:kp=nan",
    "exfast:kp=inf", "exfast:kp=[1, 2]", "exfast:kp=abc", "exfast:delta_max=-1", "classical:rate_limit=none",
    "classical:rate_limit='inf'", "classical:algorithm=LD_FOO", "nlopt:algorithm=5", "exfast:cost={horizon=0}",
    "exfast:cost={bogus=1}", "exfast:observer=1", "pd:horizon=2", "exfast:fk_max_iterations=500",
]  # fmt: skip


def _python_accepts(build) -> bool:
    try:
        build()
    except ValueError:
        return False
    return True


def _harness_accepts(args: list[str]) -> tuple[bool, str]:
    proc = subprocess.run([str(harness.find_binary()), *args, "--dry-run"], capture_output=True, text=True, timeout=60)
    assert proc.returncode in (0, 2), proc.stderr  # 2: bad arguments, never a crash
    if proc.returncode == 0:
        json.loads(proc.stdout)  # the settings objects
    return proc.returncode == 0, proc.stderr.strip()


@pytest.mark.parametrize("spec", SPECS)
def test_a_controller_spec_is_accepted_by_both_or_by_neither(spec):
    python = _python_accepts(lambda: config.parse_controller(spec).build())
    harness_ok, message = _harness_accepts(["--controller", spec])
    assert harness_ok == python, f"python {'accepts' if python else 'rejects'} {spec!r}; the harness: {message}"


def test_both_sides_of_the_list_are_exercised():
    accepted = [s for s in SPECS if _python_accepts(lambda s=s: config.parse_controller(s).build())]
    assert 30 < len(accepted) < len(SPECS) - 20


TABLES = [
    ("kind = 'exfast'\nhorizon = 3\n", True),
    ("kind = 'exfast'\n[cost]\nhorizon = 3\n", True),
    ("kind = 'exfast'\n[parameterization]\nlambda = 120.0\n", True),
    ("kind = 'exfast'\nlambda_ = 120.0\n", True),
    ("kind = 'exfast'\nlabel = 'tuned'\n[model]\nplate_mass = 0.3\n", True),
    ("kind = 'classical'\nrate_limit = inf\n", True),
    ("kind = 'exfast'\nlambda = 120.0\n", False),
    ("kind = 'exfast'\nnmpc_enabled = false\n", False),
    ("kind = 'exfast'\n[cost]\nbogus = 1\n", False),
    ("kind = 'exfast'\nhorizon = 0\n", False),
    ("kind = 'classical'\nrate_limit = 'none'\n", False),
    ("kind = 'exfast'\n[model]\nplate_mass = -1.0\n", False),
    ("kind = 'exfast'\n[model]\nbogus = 1.0\n", False),
    ("kind = 'mpc'\n", False),
]


@pytest.mark.parametrize("table, accepted", TABLES, ids=[t for t, _ in TABLES])
def test_a_controller_table_is_accepted_by_both_or_by_neither(tmp_path, table, accepted):
    path = tmp_path / "c.toml"
    path.write_text("[controller]\n" + "\n".join(
        line if not line.startswith("[") else "[controller." + line[1:] for line in table.splitlines()) + "\n")
    python = _python_accepts(lambda: [c.build() for c in config.load_toml(path).controllers])
    harness_ok, message = _harness_accepts(["--config", str(path)])
    assert python == accepted, table
    assert harness_ok == python, message


def test_the_period_of_the_loop_is_the_one_difference():
    # Python runs any T_e; the harness's controller runs at its loop's period (--period-us).
    assert _python_accepts(lambda: config.parse_controller("exfast:period=2e-4").build())
    ok, message = _harness_accepts(["--controller", "exfast:period=2e-4"])
    assert not ok and "differs from the loop's period" in message
    assert _harness_accepts(["--controller", "exfast:period=2e-4", "--period-us", "200"])[0]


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


def test_every_kind_and_alias_of_the_cli_is_the_binarys():
    # The binary keeps its own copy of config.KIND_ALIASES (C++ cannot read the Python table):
    # a kind or alias added on one side only fails here.
    for name in [*config.CONTROLLER_KINDS, *config.KIND_ALIASES]:
        ok, message = _harness_accepts(["--controller", name])
        assert ok, f"{name}: {message}"
        report = json.loads(subprocess.run([str(harness.find_binary()), "--controller", name, "--dry-run"],
                                           capture_output=True, text=True, check=True).stdout)  # fmt: skip
        assert report["controller"]["kind"] == config.canonical_kind(name)
