"""The experiment commands of veloce-rt: help everywhere, clear errors for bad arguments,
simulate / compare / bench end to end on short runs."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from veloce_rt import cli

COMMANDS = ("reproduce", "simulate", "compare", "bench", "plot", "sweep", "harness")


def _exit_code(argv) -> int:
    try:
        return cli.main(argv)
    except SystemExit as e:  # argparse's own errors
        return int(e.code)


@pytest.mark.parametrize("command", COMMANDS)
def test_help_everywhere(command, capsys):
    assert _exit_code([command, "--help"]) == 0
    assert f"veloce-rt {command}" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv, message",
    [
        (["simulate", "--controller", "fuzzy"], "unknown kind 'fuzzy'"),
        (["simulate", "--set", "bogus=1"], "unknown name 'bogus'"),
        (["simulate", "--set", "horizon=0"], "horizon"),
        (["simulate", "--set", "horizon"], "expected NAME=VALUE"),
        (["simulate", "--plant", "payload=0.1"], "unknown name 'payload'"),
        (["simulate", "--robot", "plate_mass=-1"], "plate_mass"),
        (["simulate", "--robot-error", "plate_mass=abc"], "robot_error.plate_mass: expected a finite number, got 'abc'"),
        (["simulate", "--model", "bogus=1"], "bogus"),
        (["simulate", "--waypoints", "1,2,3"], "waypoints"),
        (["simulate", "--waypoints", "0,0,-2000,0; 0,0,-625,0", "--duration", "0.1"], "out of reach"),
        (["simulate", "--config", "/nonexistent/exp.toml"], "cannot read"),
        (["simulate", "--duration", "-1"], "positive"),
        (["simulate", "--scenario", "moon"], "invalid choice"),
        (["compare", "pd", "exfast:kp"], "expected NAME=VALUE"),
        (["compare", "nope"], "unknown kind"),
        (["bench", "--horizons", "0"], "integers >= 1"),
        (["bench", "--horizons", "x"], "integers"),
        (["reproduce", "--workers", "0"], ">= 1"),
        (["plot", "/nonexistent/dir"], "not a directory"),
        (["sweep"], "no parameters"),
        (["sweep", "--param", "moon.x=1"], "NAMESPACE.NAME"),
        (["sweep", "--param", "plant.payload_mass"], "NAME=VALUES"),
        (["sweep", "--param", "plant.payload_mass=uniform(0,1)"], "--samples"),
        (["sweep", "--param", "plant.payload_mass=gamma(1,2)", "--samples", "2"], "unknown distribution"),
        (["sweep", "--param", "candidate.bogus=1,2"], "unknown name 'bogus'"),
        (["sweep", "--param", "plant.payload_mass=0,1", "--scheduler", "tcp://127.0.0.1:9"], "Dask scheduler"),
        (["sweep", "--param", "plant.payload_mass=0,1", "--samples", "-2"], ">= 0"),
    ],
)
def test_bad_arguments_exit_non_zero_with_a_one_line_message(argv, message, capsys, tmp_path):
    code = _exit_code([*argv, "--no-progress"] if argv[0] not in ("plot",) else argv)
    err = capsys.readouterr().err
    assert code != 0
    assert "error" in err and message in err, err
    assert "Traceback" not in err


def test_errors_in_a_subprocess_have_no_traceback():
    r = subprocess.run(
        [sys.executable, "-m", "veloce_rt.cli", "simulate", "--controller", "fuzzy"], capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 1
    assert r.stderr.strip().count("\n") == 0 and "unknown kind" in r.stderr
    assert "Traceback" not in r.stderr


def test_simulate_writes_a_log_and_a_table(tmp_path, capsys):
    out = tmp_path / "sim"
    argv = ["simulate", "--controller", "exfast:horizon=2", "--set", "lambda_=150", "--scenario", "short", "--duration", "0.4",
            "--plant", "payload_mass=0.05", "--robot-error", "actuator_inertia=0.1", "--out", str(out), "--no-progress"]  # fmt: skip
    assert cli.main(argv) == 0
    assert "RMSE_tra [mm]" in capsys.readouterr().out
    doc = json.loads((out / "simulate.json").read_text())
    (row,) = doc["rows"]
    assert row["kind"] == "exfast" and row["rmse_tra_mm"] > 0
    assert doc["plant"]["options"] == {"payload_mass": 0.05} and doc["plant"]["robot_error"] == {"actuator_inertia": 0.1}
    assert (out / "logs" / "exfast.npz").is_file() and (out / "fig7_cartesian_errors.png").is_file()
    from veloce_rt.runs import RunLog

    log = RunLog.load(out / "logs" / "exfast.npz")
    assert log.meta["controller_settings"]["horizon"] == 2 and log.meta["controller_settings"]["lambda_"] == 150
    assert log.meta["steps"] == 4000


def test_compare_puts_controllers_side_by_side(tmp_path, capsys):
    out = tmp_path / "cmp"
    argv = ["compare", "pd", "exfast", "exfast:horizon=2,label='N_p 2'", "--waypoints", "0,0,-580,0; 0,0,-625,0",
            "--move-time", "0.2", "--dwell", "0.1", "--ideal-sensors", "--out", str(out), "--no-progress"]  # fmt: skip
    assert cli.main(argv) == 0
    text = capsys.readouterr().out
    assert "Standard PD" in text and "N_p 2" in text
    doc = json.loads((out / "compare.json").read_text())
    assert [r["name"] for r in doc["rows"]] == ["pd", "exfast", "exfast_2"]
    assert doc["rows"][1]["improvement_tra_pct"] == pytest.approx(
        100 * (doc["rows"][0]["rmse_tra_mm"] - doc["rows"][1]["rmse_tra_mm"]) / doc["rows"][0]["rmse_tra_mm"]
    )
    assert doc["scenario"]["preset"] == "custom"
    for png in out.glob("*.png"):
        png.unlink()
    assert cli.main(["plot", str(out)]) == 0
    assert (out / "fig11_torques.png").is_file()


def test_bench_reports_median_p99_max(tmp_path, capsys):
    assert cli.main(["bench", "--horizons", "1,2", "--duration", "0.2", "--out", str(tmp_path), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "median [us]" in text and "p99 [us]" in text and "Google Benchmark" in text
    b = json.loads((tmp_path / "bench.json").read_text())
    assert [r["horizon"] for r in b["rows"]] == [None, 1, 2]
    for r in b["rows"]:
        assert 0 < r["median_us"] <= r["p99_us"] <= r["max_us"]
