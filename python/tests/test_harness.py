"""veloce_rt.harness: the installed veloce-rt-harness binary, run briefly under SCHED_OTHER.

Mirrors rt_harness/tests: reports must be consistent whatever the machine's timing (no
assertion on how fast anything is), injected faults must show, bad arguments must raise.
"""

from __future__ import annotations

import json
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

import veloce_rt
from veloce_rt import cli, harness

# Unprivileged and machine-neutral: SCHED_OTHER, no PM QoS request on /dev/cpu_dma_latency.
QUIET = dict(priority=0, cpu_dma_latency_us=-1)
SUMMARIES = ("latency_us", "tet_us", "plant_us", "response_us", "jitter_us")


def assert_consistent(report: dict) -> None:
    cycles = report["cycles"]
    assert report["schema"] == "veloce-rt-harness/1"
    assert report["version"] == veloce_rt.__version__
    assert cycles["counted"] == cycles["executed"] - cycles["ignored"]
    hist = report["histogram"]
    assert hist["bin_us"] == 1 and len(hist["counts"]) == hist["bins"]
    assert sum(hist["counts"]) + hist["overflow"] == hist["total"] == cycles["counted"]
    for name in SUMMARIES:
        s = report[name]
        assert s["min"] <= s["p50"] <= s["p99"] <= s["p99_9"] <= s["p99_99"] <= s["max"], name
        assert s["min"] <= s["mean"] <= s["max"], name
    for name in SUMMARIES[:4]:
        assert report[name]["count"] == cycles["counted"], name
    assert report["tet_us"]["min"] > 0
    assert report["response_us"]["min"] >= report["latency_us"]["min"]
    assert sum(report["controller_stats"]["status_counts"].values()) == cycles["counted"]
    deadline = report["deadline"]
    assert 0 <= deadline["misses"] <= deadline["overruns"] <= cycles["counted"]
    assert deadline["longest_miss_run"] <= deadline["misses"]
    assert math.isclose(deadline["miss_rate"], deadline["misses"] / cycles["counted"])
    assert report["faults"]["torques_finite"] is True
    for key in ("minor_faults", "major_faults", "voluntary_context_switches", "involuntary_context_switches"):
        assert report["rusage"][key] >= 0
    system = report["system"]
    assert system["kernel"]["sysname"] == "Linux" and system["preemption_model"] and system["online_cpus"] >= 1
    rt = report["realtime"]
    assert rt["priority_requested"] == report["config"]["priority"]
    assert isinstance(rt["mlockall"]["ok"], bool)


def test_the_installed_package_ships_the_binary():
    packaged = Path(veloce_rt.__file__).resolve().parent / "bin" / harness.BINARY_NAME
    assert packaged.is_file(), "pip install . must put veloce-rt-harness into veloce_rt/bin"
    assert harness.find_binary() == packaged


@pytest.mark.parametrize("controller", harness.CONTROLLERS)
def test_a_short_run_gives_a_consistent_report(controller):
    report = harness.run(controller, duration_s=0.3, ignore_first=50, **QUIET)
    assert report["controller"]["kind"] == controller
    if controller in ("none", "pd", "nlopt", "classical"):
        assert report["controller"]["name"].startswith(controller)  # e.g. nlopt_LD_SLSQP
    # Every parameter of the controller's model, from the field list; null when model-free.
    if controller in ("none", "pd"):
        assert report["controller"]["model"] is None
    else:
        model = report["controller"]["model"]
        assert list(model) == [leaf["path"] for leaf in veloce_rt.VeloceParams.schema()]
        assert veloce_rt.VeloceParams(**model) == veloce_rt.VeloceParams()
    assert report["cycles"]["executed"] == report["cycles"]["requested"] == 3000
    assert report["cycles"]["ignored"] == 50
    assert report["cycles"]["halted"] is False
    assert report["realtime"]["policy"] == "SCHED_OTHER"
    assert report["config"]["period_us"] == 100
    assert_consistent(report)
    assert report["faults"]["fault_cycles"] == 0
    if controller == "none":
        assert report["plant"] is None
    else:
        assert report["plant"]["options"]["period"] == pytest.approx(1e-4)  # every PlantOptions field, C++ names
        assert report["tracking"]["max_abs_torque_nm"] > 0
    if controller == "exfast":
        settings = report["controller"]["settings"]
        assert settings["pd"]["kp"] == 4000 and settings["pd"]["kd"] == 110
        assert settings["parameterization"]["lambda"] == 180
        assert report["controller_stats"]["iterations"]["max"] > 0


@pytest.mark.parametrize("controller", ["pd", "exfast"])
def test_an_injected_nan_latches_the_fault_with_zero_finite_torques(controller, tmp_path):
    dump = tmp_path / "cycles.npy"
    report = harness.run(controller, duration_s=0.3, extra_args=("--inject-nan-at-s", "0.1", "--inject-joint", "2"), dump=dump, **QUIET)
    faults = report["faults"]
    assert faults["injections"] == [{"kind": "nan", "cycle": 1000, "time_s": pytest.approx(0.1), "joint": 2}]
    assert faults["first_fault_cycle"] == 1000
    assert faults["fault_cycles"] == 2000
    assert faults["controller_faulted_at_end"] is True
    assert faults["torques_finite"] is True and faults["max_abs_torque_while_faulted_nm"] == 0
    assert "latched kFault at cycle 1000" in faults["reaction"]
    assert report["controller_stats"]["status_counts"]["fault"] == 2000
    assert_consistent(report)
    cycles = np.load(dump)
    assert cycles.shape == (3000,)
    assert np.isnan(cycles["q"][1000, 2]) and np.all(np.isfinite(cycles["q"][:1000]))
    assert np.all(cycles["torque"][1000:] == 0) and np.all(np.isfinite(cycles["torque"]))
    assert np.all(cycles["status"][1000:] == 4) and np.all(cycles["status"][:1000] != 4)


def test_the_dump_matches_the_report(tmp_path):
    dump = tmp_path / "cycles.npy"
    report = harness.run("exfast", duration_s=0.2, dump=dump, **QUIET)
    cycles = np.load(dump)
    assert len(cycles) == report["cycles"]["executed"]
    assert cycles["latency_ns"].min() * 1e-3 == pytest.approx(report["latency_us"]["min"])
    assert cycles["tet_ns"].max() * 1e-3 == pytest.approx(report["tet_us"]["max"])
    assert int(np.count_nonzero(cycles["flags"] & 1)) == report["deadline"]["misses"]
    assert int(cycles["skipped"].sum()) == report["deadline"]["skipped_periods"]
    assert np.all(np.diff(cycles["release_ns"]) >= 100_000)
    assert np.all(cycles["response_ns"] >= cycles["latency_ns"] + cycles["tet_ns"])


def test_an_injected_overrun_is_a_miss_and_can_halt_the_loop():
    extra = ("--inject-overrun-at-cycle", "500", "--overrun-us", "500")
    report = harness.run("pd", duration_s=0.2, extra_args=extra, **QUIET)
    assert report["deadline"]["misses"] >= 1 and report["deadline"]["skipped_periods"] >= 4
    assert report["tet_us"]["max"] >= 500
    assert report["faults"]["injections"][0]["kind"] == "overrun"
    halted = harness.run("none", duration_s=0.2, halt_after_misses=1, extra_args=extra, **QUIET)
    assert halted["cycles"]["halted"] is True
    assert halted["cycles"]["halt_reason"] == "consecutive_deadline_misses"
    assert halted["cycles"]["executed"] == halted["cycles"]["halt_cycle"] + 1 <= 501
    assert_consistent(halted)


def test_the_realistic_robot_past_the_following_error_limit_trips_the_harness(tmp_path):
    # The realistic plant (3 degree following-error limit) and a PD with a tenth of a newton
    # metre or two: the plate sags, the error passes the limit, and the drives trip as in
    # simulate(): that cycle's torque is not sent and the loop stops (rt_harness/tests has the
    # C++ proof that it is the cycle simulate() trips at).
    config = tmp_path / "realistic.toml"
    config.write_text("[controller]\nkind = 'pd'\ntorque_limit = 0.2\n[plant]\nrealistic = true\n")
    dump = tmp_path / "cycles.npy"
    report = harness.run("pd", duration_s=0.5, config=config, dump=dump, **QUIET)
    trip, cycles = report["trip"], report["cycles"]
    assert trip["tripped"] is True
    assert trip["limit_rad"] == pytest.approx(math.radians(3.0))
    assert trip["following_error_rad"] > trip["limit_rad"]
    assert trip["joint"] in (0, 1, 2, 3)
    assert 0 < trip["cycle"] < 5000 and trip["time_s"] == pytest.approx(trip["cycle"] * 1e-4)
    assert cycles["halted"] is True and cycles["halt_reason"] == "following_error_trip"
    assert cycles["halt_cycle"] == trip["cycle"] and cycles["executed"] == trip["cycle"] + 1
    assert "The drives tripped on the following error" in report["faults"]["reaction"]
    assert_consistent(report)
    rows = np.load(dump)
    assert np.all(rows["torque"][-1] == 0) and rows["flags"][-1] & 128
    assert not np.any(rows["flags"][:-1] & 128)
    # The binary's own exit code for a tripped run (docs/harness.md): 5.
    argv = ["--config", str(config), "--duration-s", "0.5", "--priority", "0", "--cpu-dma-latency", "-1", "--quiet"]
    r = subprocess.run([str(harness.find_binary()), *argv], capture_output=True, text=True, timeout=60)
    assert r.returncode == harness.EXIT_TRIPPED == 5, r.stderr
    # The same robot within its limit runs on: no trip, the limit still reported.
    calm = harness.run("pd", duration_s=0.2, config=config, settings={"torque_limit": 8.0}, **QUIET)
    assert calm["trip"]["tripped"] is False and calm["trip"]["cycle"] is None
    assert calm["trip"]["limit_rad"] == pytest.approx(math.radians(3.0))
    assert calm["cycles"]["halted"] is False


def test_time_scaling_slows_a_weak_controller_down_and_the_report_says_so(tmp_path):
    # pd_ff with 1 N m on the realistic robot: the harness's scenario asks more than 0.75 N m
    # (the margin's share) in its moves, so the governor slows them; the run covers 0.6 s of
    # path time in more cycles (docs/harness.md section 4c).
    config = tmp_path / "weak.toml"
    config.write_text("[controller]\nkind = 'pd_ff'\ntorque_limit = 1.0\n[plant]\nrealistic = true\n")
    report = harness.run("pd_ff", duration_s=0.6, config=config, time_scaling=True, **QUIET)
    ts = report["time_scaling"]
    assert ts["enabled"] is True and report["config"]["time_scaling"] is True
    assert ts["settings"]["torque_limit"] == 1.0 and ts["torque_limit_source"] == "controller"
    assert ts["completed"] is True and ts["path_cycles"] == 6000 and ts["max_cycles"] == 24000
    assert report["cycles"]["executed"] == 6000 + round(ts["time_lost_s"] / 1e-4)
    assert ts["time_lost_s"] > 0 and 0 < ts["min_path_speed"] < 1 and 0 < ts["slowed_share"] < 1
    assert 0 <= ts["saturated_share"] <= ts["slowed_share"] and ts["holding_steps"] == 0
    # The bounds are of the path the run covers (0.6 s of the >= 13 s reference), as simulate() gives them.
    assert ts["reference_duration_s"] >= 13 and ts["nominal_duration_s"] == pytest.approx(0.6)
    assert ts["nominal_duration_s"] - 1e-9 <= ts["time_optimal_duration_s"] <= ts["planned_duration_s"]
    assert ts["planned_duration_s"] == pytest.approx(ts["nominal_duration_s"] + ts["time_lost_s"], rel=0.02)
    assert ts["step_us"]["median"] <= ts["step_us"]["p99"] <= ts["step_us"]["max"]
    assert report["trip"]["tripped"] is False
    assert_consistent(report)
    # A [time_scaling] table sets the governor (and turns it on); without either it is off.
    config.write_text(config.read_text() + "[time_scaling]\nmargin = 0.4\n")
    assert harness.run("pd_ff", duration_s=0.05, config=config, **QUIET)["time_scaling"]["settings"]["margin"] == 0.4
    assert harness.run("pd_ff", duration_s=0.05, **QUIET)["time_scaling"] == {"enabled": False}
    with pytest.raises(ValueError, match="time_scaling must be True or False"):
        harness.build_args("pd_ff", time_scaling=1)
    with pytest.raises(ValueError, match="time_scaling governs the reference"):
        harness.run("none", duration_s=0.05, time_scaling=True, **QUIET)


def test_require_rt_either_gets_real_time_or_refuses():
    try:
        report = harness.run("none", duration_s=0.05, priority=80, require_rt=True, cpu_dma_latency_us=-1)
    except PermissionError as e:  # an unprivileged machine
        assert "--require-rt" in str(e)
    else:  # a privileged one: what was asked is what ran
        assert report["realtime"]["policy"] == "SCHED_FIFO" and report["realtime"]["priority"] == 80
        assert report["realtime"]["mlockall"]["ok"] is True and report["realtime"]["warnings"] == []


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(controller="mpc"), "controller: expected one of none, pd, pd_ff, exfast"),
        (dict(duration_s=-1.0), "duration_s must be positive"),
        (dict(duration_s=float("nan")), "duration_s: expected a number of seconds"),
        (dict(duration_s="1"), "duration_s must be a number"),
        (dict(cycles=0), "cycles must be positive"),
        (dict(period_us=0), r"period_us must lie in \[10, 1000000\]"),
        (dict(period_us=12.5), "period_us must be a whole number"),
        (dict(priority=100), r"priority must lie in \[0, 99\]"),
        (dict(priority=True), "priority must be a whole number"),
        (dict(cpu=-1), "cpu: expected a CPU number"),
        (dict(priority=0, require_rt=True), "require_rt needs a SCHED_FIFO priority"),
        (dict(policy_overrun="drop"), "policy_overrun: expected skip or catchup"),
        (dict(ignore_first=-1), "ignore_first must lie in"),
        (dict(dump="cycles.txt"), "dump must name a .csv or .npy file"),
        (dict(extra_args="--quiet"), "extra_args must be a sequence of strings"),
        (dict(extra_args=("--bogus",)), "unknown option --bogus"),  # found by the binary
        (dict(extra_args=("--inject-nan-at-s", "9")), "past the end of the run"),
        (dict(duration_s=0.1, ignore_first=5000), "ignore_first must lie in"),
    ],
)
def test_bad_arguments_raise_value_error(kwargs, message):
    # The binary checks every value (harness.py only passes them through, checking the Python
    # types it cannot see); its message names the keyword given to run().
    args = dict(duration_s=0.05, **QUIET)
    if "cycles" in kwargs:
        del args["duration_s"]  # the two together are refused (not one dropped)
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        harness.run(**args)


@pytest.mark.parametrize("argv", [["--period-us", "x"], ["--controller"], ["--bogus"], ["--cycles", "0"], ["stray"]])
def test_the_binary_exits_two_with_a_message_on_bad_arguments(argv):
    r = subprocess.run([str(harness.find_binary()), *argv], capture_output=True, text=True, timeout=60)
    assert r.returncode == harness.EXIT_BAD_ARGUMENTS
    assert r.stderr.startswith("veloce-rt-harness: error: ")
    assert r.stdout == ""


def test_the_binary_prints_help():
    r = subprocess.run([str(harness.find_binary()), "--help"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and "--inject-nan-at-s" in r.stdout


def test_the_cli_subcommand_runs_the_harness(tmp_path, capfd):
    report = tmp_path / "report.json"
    argv = ["harness", "--controller", "none", "--cycles", "500", "--priority", "0", "--json", str(report)]
    assert cli.main([*argv, "--", "--cpu-dma-latency", "-1"]) == 0
    out = capfd.readouterr().out
    assert "controller none, 500 of 500 cycles" in out and "deadline misses" in out
    assert report.stat().st_size > 0


def test_the_cli_subcommand_passes_time_scaling(tmp_path, capfd):
    report = tmp_path / "report.json"
    argv = ["harness", "--controller", "pd_ff", "--cycles", "300", "--priority", "0", "--time-scaling", "--json", str(report)]
    assert cli.main([*argv, "--", "--cpu-dma-latency", "-1"]) == 0
    out = capfd.readouterr().out
    assert "pd_ff, 300 of up to 1200 cycles" in out and "time scaling: 300 cycles of path covered in 300 cycles" in out
    assert json.loads(report.read_text())["time_scaling"]["enabled"] is True
    # Not dropped from a sweep: refused.
    assert cli.main(["harness", "--sweep", "horizon=1", "--time-scaling", "--priority", "0"]) != 0
    assert "give --sweep or --time-scaling, not both" in capfd.readouterr().err


@pytest.mark.parametrize("argv", [["harness", "--period-us", "0"], ["harness", "--controller", "x"], ["harness", "--", "--bogus"]])
def test_the_cli_subcommand_rejects_bad_arguments(argv, capfd):
    try:
        code = cli.main(argv)
    except SystemExit as e:  # argparse's own rejections
        code = e.code
    assert code != 0
    assert "error" in capfd.readouterr().err


def test_a_horizon_sweep_writes_a_table_against_the_baseline(tmp_path):
    result = harness.sweep("horizon=1,5", duration_s=0.1, out=tmp_path, **QUIET)
    assert result["setting"] == "horizon"
    rows = result["rows"]
    assert [r["horizon"] for r in rows] == ["1", "5"]
    assert [r["applied"] for r in rows] == [1, 5]  # the controller ran with the swept horizon
    for r in rows:
        assert r["cycles"] == 1000
        assert 0 < r["tet_p50_us"] <= r["tet_p99_9_us"] <= r["tet_max_us"]
        assert r["ok_steps"] + r["max_iterations_steps"] + r["time_limit_steps"] <= r["cycles"]
        assert isinstance(r["pass"], bool)
        assert r["pass"] == (r["tet_p99_9_us"] < 100 and r["miss_rate"] <= r["baseline_miss_rate"] + 1e-3)
    saved = json.loads((tmp_path / "sweep_horizon.json").read_text())
    assert saved["rows"] == rows
    md = (tmp_path / "sweep_horizon.md").read_text()
    assert "| horizon | TET p50 [us]" in md and md.count("\n| 5 |") == 1


def test_a_time_budget_stops_steps_and_the_harness_counts_them():
    report = harness.run("exfast", duration_s=0.1, extra_args=("--horizon", "5", "--time-budget-us", "1"), **QUIET)
    assert report["controller"]["settings"]["solver"]["time_budget_us"] == 1.0
    assert report["controller_stats"]["status_counts"]["time_limit"] > 0
    assert_consistent(report)


@pytest.mark.parametrize("spec", ["horizon", "speed=1,2", "horizon="])
def test_a_bad_sweep_spec_raises_value_error(spec):
    with pytest.raises(ValueError, match="sweep"):
        harness.sweep(spec, duration_s=0.01, **QUIET)


def test_the_cli_sweeps_the_horizon(tmp_path, capfd):
    code = cli.main(["harness", "--sweep", "horizon=1,5", "--duration-s", "0.05", "--priority", "0",
                     "--out", str(tmp_path)])  # fmt: skip
    assert code == 0
    assert "| horizon |" in capfd.readouterr().out
    assert (tmp_path / "sweep_horizon.md").is_file()
