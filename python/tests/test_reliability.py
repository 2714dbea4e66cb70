"""Reliability (issue 12): one-line CLI errors with documented exit codes, atomic outputs and
complete result directories, strict input at the bindings, bounded simulation logs.

Every "Found" case of the issue is a test here (or in test_properties.py / the C++ suites), and
so is every case of "Reliability, round two" (the sections at the end: outputs that are not
regular files, faulted runs, dropped input, scalars given as one-element lists)."""

from __future__ import annotations

import errno
import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

import veloce_rt as vr
from veloce_rt import atomic, cli, comparison, config, experiments, runs
from veloce_rt import harness as vr_harness
from veloce_rt import reproduce as reproduce_module

FAST = ["--controller", "pd", "--scenario", "short", "--duration", "0.05", "--no-progress"]


def _run(argv):
    try:
        return cli.main(argv)
    except SystemExit as e:
        return int(e.code)


def _one_line_error(capsys):
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert "Traceback" not in err, err
    assert len(lines) == 1, err
    return lines[0]


@pytest.fixture(scope="module")
def complete_dir(tmp_path_factory):
    """A complete simulate directory (log, tables, manifest; no figures)."""
    out = tmp_path_factory.mktemp("sim") / "out"
    assert cli.main(["simulate", *FAST, "--out", str(out), "--no-figures"]) == 0
    return out


def _copy(src: Path, dst: Path) -> Path:
    import shutil

    shutil.copytree(src, dst)
    return dst


# --- 1. CLI: one line, a documented exit code, no traceback ------------------------------------


@pytest.mark.parametrize("command", ["simulate", "compare", "reproduce"])
def test_out_naming_an_existing_file_is_one_line(command, tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("keep me")
    argv = {
        "simulate": ["simulate", *FAST, "--out", str(f)],
        "compare": ["compare", "pd", "--scenario", "short", "--duration", "0.05", "--no-progress", "--out", str(f)],
        "reproduce": ["reproduce", "--quick", "--no-harness", "--no-progress", "--out", str(f)],
    }[command]
    assert _run(argv) == cli.EXIT_ERROR
    line = _one_line_error(capsys)
    assert "is a file, not a directory" in line and "--out" in line
    assert f.read_text() == "keep me"


def test_out_below_an_existing_file_is_one_line(tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("x")
    assert _run(["simulate", *FAST, "--out", str(f / "sub")]) == cli.EXIT_ERROR
    assert "is a file, not a directory" in _one_line_error(capsys)


@pytest.mark.parametrize("content", [b"", b"PK\x03\x04garbage"])
def test_plot_on_a_zero_byte_or_truncated_log_is_one_line(content, complete_dir, tmp_path, capsys):
    out = _copy(complete_dir, tmp_path / "d")
    log = next((out / "logs").glob("*.npz"))
    log.write_bytes(content if content else b"")
    assert _run(["plot", str(out)]) == cli.EXIT_ERROR
    line = _one_line_error(capsys)
    assert log.name in line and "run the command again" in line


def test_plot_on_a_log_cut_in_half_is_one_line(complete_dir, tmp_path, capsys):
    out = _copy(complete_dir, tmp_path / "d")
    log = next((out / "logs").glob("*.npz"))
    data = log.read_bytes()
    log.write_bytes(data[: len(data) // 2])
    assert _run(["plot", str(out)]) == cli.EXIT_ERROR
    assert "not a veloce-rt run log, or a truncated one" in _one_line_error(capsys)


@pytest.mark.parametrize("code, word", [(errno.ENOSPC, "space"), (errno.EROFS, "read-only"), (errno.EACCES, "permission")])
def test_full_or_read_only_disk_is_one_line_and_leaves_no_partial_file(code, word, tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    real_replace = os.replace

    def failing_replace(src, dst):
        if str(dst).endswith(".npz"):
            raise OSError(code, os.strerror(code), str(dst))
        return real_replace(src, dst)

    monkeypatch.setattr(atomic.os, "replace", failing_replace)
    assert _run(["simulate", *FAST, "--out", str(out), "--no-figures"]) == cli.EXIT_OUTPUT
    line = _one_line_error(capsys)
    assert os.strerror(code) in line and word in line.lower()
    # Nothing half-written: no log, no temporary file, no manifest; the directory says why.
    assert not list(out.rglob("*.npz")) and not list(out.rglob("*.tmp"))
    assert not (out / "manifest.json").exists()
    assert (out / experiments.INCOMPLETE).exists()


def test_a_write_that_fails_midway_keeps_the_previous_file(tmp_path, monkeypatch):
    p = tmp_path / "table.json"
    atomic.write_json(p, {"old": 1})

    class Full(OSError):
        pass

    real_open = open

    def open_then_fail(file, mode="r", *a, **k):
        f = real_open(file, mode, *a, **k)
        if "w" in mode and str(file).endswith(".tmp"):
            f.write(b"{\"half")
            f.close()
            raise OSError(errno.ENOSPC, "No space left on device")
        return f

    monkeypatch.setattr("builtins.open", open_then_fail)
    with pytest.raises(OSError):
        atomic.write_json(p, {"new": 2})
    monkeypatch.undo()
    assert json.loads(p.read_text()) == {"old": 1}
    assert [q.name for q in tmp_path.iterdir()] == ["table.json"]


def test_atomic_files_get_the_usual_permissions(tmp_path):
    p = atomic.write_text(tmp_path / "a.txt", "x")
    mask = os.umask(0)
    os.umask(mask)
    assert p.stat().st_mode & 0o777 == 0o666 & ~mask


def test_an_unexpected_exception_is_one_line_with_exit_70_and_debug_shows_it(tmp_path, capsys, monkeypatch):
    def boom(*a, **k):
        raise RuntimeError("kaboom")

    monkeypatch.setattr(comparison, "run_many", boom)
    assert _run(["simulate", *FAST]) == cli.EXIT_INTERNAL
    line = _one_line_error(capsys)
    assert "internal error" in line and "kaboom" in line and "--debug" in line
    with pytest.raises(RuntimeError, match="kaboom"):
        cli.main(["--debug", "simulate", *FAST])
    with pytest.raises(RuntimeError, match="kaboom"):
        cli.main(["simulate", *FAST, "--debug"])


def test_exit_codes_are_documented():
    doc = (Path(__file__).resolve().parents[2] / "docs" / "experiments.md").read_text()
    section = doc.split("## Exit codes", 1)[1].split("\n## ", 1)[0]
    for code in (cli.EXIT_OK, cli.EXIT_ERROR, cli.EXIT_USAGE, cli.EXIT_RUN_STOPPED, cli.EXIT_OUTPUT, cli.EXIT_FAULTED,
                 cli.EXIT_INTERNAL, cli.EXIT_INTERRUPTED):  # fmt: skip
        assert f"| {code} |" in section, code


def test_a_subprocess_error_has_no_traceback(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    r = subprocess.run([sys.executable, "-m", "veloce_rt.cli", "simulate", *FAST, "--out", str(f)],
                       capture_output=True, text=True, timeout=120)  # fmt: skip
    assert r.returncode == cli.EXIT_ERROR
    assert "Traceback" not in r.stderr and r.stderr.strip().count("\n") == 0, r.stderr


# --- 2. Atomic outputs, complete directories ---------------------------------------------------


def test_a_complete_directory_has_its_manifest_and_no_temporary_files(complete_dir):
    assert (complete_dir / "manifest.json").exists()
    assert not (complete_dir / experiments.INCOMPLETE).exists()
    assert not list(complete_dir.rglob("*.tmp"))
    experiments.check_complete(complete_dir)


def test_plot_refuses_a_directory_without_manifest(complete_dir, tmp_path, capsys):
    out = _copy(complete_dir, tmp_path / "d")
    (out / "manifest.json").unlink()
    assert _run(["plot", str(out)]) == cli.EXIT_ERROR
    assert "no manifest.json" in _one_line_error(capsys)


def test_plot_refuses_a_corrupted_manifest(complete_dir, tmp_path, capsys):
    out = _copy(complete_dir, tmp_path / "d")
    (out / "manifest.json").write_text('{"command": "simu')
    assert _run(["plot", str(out)]) == cli.EXIT_ERROR
    assert "manifest.json" in _one_line_error(capsys)


def test_plot_refuses_a_directory_missing_a_listed_log(complete_dir, tmp_path, capsys):
    out = _copy(complete_dir, tmp_path / "d")
    next((out / "logs").glob("*.npz")).unlink()
    assert _run(["plot", str(out)]) != 0
    assert "run the command again" in _one_line_error(capsys)


def test_report_refuses_an_incomplete_directory(complete_dir, tmp_path):
    from veloce_rt import report

    out = _copy(complete_dir, tmp_path / "d")
    (out / "manifest.json").unlink()
    with pytest.raises(ValueError, match="no manifest.json"):
        report.write_report(out)
    assert not (out / "report.html").exists()


def test_ctrl_c_during_reproduce_marks_the_directory_and_plot_refuses_it(tmp_path, capsys, monkeypatch):
    out = tmp_path / "r"
    out.mkdir()
    (out / "manifest.json").write_text('{"command": "reproduce"}')  # a stale one from an earlier run

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    from veloce_rt import plots

    monkeypatch.setattr(plots, "paper_figures", interrupted)
    monkeypatch.setattr(reproduce_module, "REPRODUCE_VARIANTS", reproduce_module.REPRODUCE_VARIANTS[:1])
    monkeypatch.setattr(reproduce_module, "ScenarioSpec", lambda *a, **k: vr_scenario_short())
    assert _run(["reproduce", "--quick", "--no-harness", "--no-progress", "--out", str(out)]) == cli.EXIT_INTERRUPTED
    err = capsys.readouterr().err
    assert "interrupted" in err and "Traceback" not in err
    assert not (out / "manifest.json").exists(), "the stale manifest must not make the directory look complete"
    assert "interrupted" in (out / experiments.INCOMPLETE).read_text()
    assert list((out / "logs").glob("*.npz")), "the logs written before Ctrl-C are there, marked incomplete"
    assert _run(["plot", str(out)]) == cli.EXIT_ERROR
    assert "incomplete" in _one_line_error(capsys)


def vr_scenario_short():
    from veloce_rt.config import ScenarioSpec

    return ScenarioSpec("short", duration=0.05)


def test_a_new_run_into_an_old_directory_replaces_the_marker(complete_dir, tmp_path):
    out = _copy(complete_dir, tmp_path / "d")
    experiments.mark_incomplete(out, "test")
    assert cli.main(["simulate", *FAST, "--out", str(out), "--no-figures"]) == 0
    assert not (out / experiments.INCOMPLETE).exists()
    experiments.check_complete(out)


def test_bench_and_sweep_outputs_end_with_a_manifest(tmp_path):
    from veloce_rt import sweep

    result = {"rows": [{"a": 1, "b": [1, 2]}], "spec": {"axes": []}}
    monkey_plots = sweep.plot_results
    try:
        sweep.plot_results = lambda r, out: []
        paths = sweep.write_results(result, tmp_path / "s")
    finally:
        sweep.plot_results = monkey_plots
    assert {p.name for p in paths} == {"sweep.json", "sweep.csv"}
    assert json.loads((tmp_path / "s" / "manifest.json").read_text())["command"] == "sweep"


# --- 4. Bounded memory: log_every, views, compressed float32 logs ------------------------------


def test_log_every_keeps_every_nth_row_of_the_same_run():
    traj = vr.paper_scenario()
    full = vr.simulate(vr.PD(), traj, duration=0.05)
    kept = vr.simulate(vr.PD(), traj, duration=0.05, log_every=10)
    assert full.steps == 500 and kept.steps == 50
    assert kept.simulated_steps == 500 and kept.log_every == 10
    np.testing.assert_array_equal(kept.t, full.t[::10])
    np.testing.assert_array_equal(kept.X_true, full.X_true[::10])
    np.testing.assert_array_equal(kept.tau_applied, full.tau_applied[::10])


@pytest.mark.parametrize("bad", [0, -1, 1.5, "2", True, None])
def test_log_every_must_be_a_positive_integer(bad):
    with pytest.raises(ValueError, match="log_every"):
        vr.simulate(vr.PD(), vr.paper_scenario(), duration=0.01, log_every=bad)


def test_the_log_converts_to_numpy_without_a_copy():
    r = vr.simulate(vr.PD(), vr.paper_scenario(), duration=0.02)
    for name in experiments.LOG_ARRAYS:
        if name == "t":  # derived from the row index, not stored (SimulationLog::time)
            continue
        a, b = getattr(r, name), getattr(r, name)
        assert np.shares_memory(a, b), name  # both views of the same C++ buffer
        assert not a.flags.writeable, name
        assert a.base is not None, name
    np.testing.assert_array_equal(r.t, np.arange(r.steps) * r.log_every * r.period)
    assert r.t.dtype == np.float64 and not r.t.flags.writeable
    X = r.X
    del r  # the view keeps the SimResult alive
    assert X.shape == (200, 4) and np.isfinite(X).all()


# Two float64 4-vectors (X_d, q_d); four float32 error 4-vectors (X_error, X_true_error, q_error,
# q_true_error) and three float32 4-vectors (qd, tau, tau_applied); iterations and iteration_bound
# (int32); compute_us and cost (float32); status (int8).
STORED_BYTES_PER_ROW = 2 * 4 * 8 + 7 * 4 * 4 + 2 * 4 + 2 * 4 + 1


def test_a_log_row_stores_193_bytes_and_time_and_poses_are_derived():
    r = vr.simulate(vr.PD(), vr.paper_scenario(), duration=0.01, log_every=1)
    stored = sum(getattr(r, name).nbytes for name in experiments.LOG_ARRAYS if name != "t")
    stored += r.iteration_bound.nbytes
    assert stored == r.steps * STORED_BYTES_PER_ROW == r.steps * 193
    assert r.compute_us.dtype == np.float32 and r.cost.dtype == np.float32 and r.status.dtype == np.int8
    for name in experiments.LOG_DERIVED:  # built on access: a new array each time, no view of the log
        a, b = getattr(r, name), getattr(r, name)
        assert a.dtype == np.float64 and not np.shares_memory(a, b) and not a.flags.writeable, name


def test_the_measured_and_true_values_are_rebuilt_in_double_from_the_float_errors():
    # X = X_d - X_error in double (SimResult, C++) and in RunLog (numpy): bit for bit the same, and
    # within float32's 2^-24 of the error of the double pose the loop used (cpp/tests/test_simulation.cpp
    # checks that bound against an independent recomputation).
    from veloce_rt.config import ControllerSpec, ScenarioSpec

    r = vr.simulate(vr.PD(), vr.paper_scenario(), duration=0.3)
    for name, (desired, error) in experiments.LOG_DERIVED.items():
        d, e = getattr(r, desired), getattr(r, error)
        assert d.dtype == np.float64 and e.dtype == np.float32
        np.testing.assert_array_equal(getattr(r, name), d - e.astype(np.float64))
        assert np.max(np.abs(e)) > 1e-6, name  # a real error is stored
    lg = experiments.run(ControllerSpec("pd"), scenario=ScenarioSpec("short", duration=0.2))
    for name in experiments.LOG_DERIVED:
        assert name in lg and name not in lg.arrays
        np.testing.assert_array_equal(lg[name], lg[experiments.LOG_DERIVED[name][0]] - lg[experiments.LOG_DERIVED[name][1]].astype(np.float64))


def test_a_600000_row_log_peaks_under_200_mb():
    # 600 000 rows: the 600 s run at log_every=10 of the issue; duration=60 at log_every=1 preallocates
    # the same rows in a tenth of the time. Peak resident memory of a fresh interpreter: VmHWM
    # of its own address space (ru_maxrss would carry over the forking pytest's size across exec).
    code = (
        "import re, veloce_rt as vr\n"
        "hwm = lambda: int(re.search(r'VmHWM:\\s+(\\d+) kB', open('/proc/self/status').read()).group(1))\n"
        "base = hwm()\n"
        "r = vr.simulate(vr.PD(), vr.paper_scenario(), duration=60, log_every=1)\n"
        "assert r.steps == 600000, r.steps\n"
        "t, X = r.t, r.X\n"
        "print(base, hwm())\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    base_kib, peak_kib = (int(v) for v in out.split())
    # the log, t (8 B a row), the built X (32 B a row) and slack
    assert (peak_kib - base_kib) * 1024 < 600000 * (STORED_BYTES_PER_ROW + 8 + 32) + 12e6
    assert peak_kib * 1024 < 185e6  # 173 MB measured (docs/experiments.md, "Memory")


def test_the_command_line_with_figures_peaks_under_200_mb_on_600000_rows(tmp_path):
    # `veloce-rt simulate --duration 600 --log-every 10 --controller pd --out DIR` of the issue keeps
    # 600 000 rows; --duration 60 --log-every 1 keeps the same rows in a tenth of the time. A fresh
    # interpreter, its own VmHWM: the run's log, the saved .npz, the figures' reductions, then (the
    # log freed) matplotlib and the seven figures (docs/experiments.md, "Memory").
    code = (
        "import re, sys\n"
        "from veloce_rt import cli\n"
        "hwm = lambda: int(re.search(r'VmHWM:\\s+(\\d+) kB', open('/proc/self/status').read()).group(1))\n"
        "rc = cli.main(['simulate', '--duration', '60', '--log-every', '1', '--controller', 'pd', '--no-progress',\n"
        "               '--out', sys.argv[1]])\n"
        "print(rc, hwm())\n"
    )
    out = tmp_path / "o"
    res = subprocess.run([sys.executable, "-c", code, str(out)], capture_output=True, text=True, check=True)
    rc, peak_kib = (int(v) for v in res.stdout.split()[-2:])
    assert rc == 0
    assert len(list(out.glob("fig*.png"))) == 7
    assert experiments.RunLog.load(out / "logs" / "pd.npz").meta["steps"] == 600000
    assert peak_kib * 1024 < 200e6, peak_kib


def test_figure_logs_keep_every_extreme_and_the_legends_rms_of_the_whole_log():
    from veloce_rt import plots
    from veloce_rt.config import ControllerSpec, ScenarioSpec

    lg = experiments.run(ControllerSpec("pd"), scenario=ScenarioSpec("paper", duration=13.0))
    n = lg.meta["steps"]
    window = plots.zoom_window([lg])
    small = plots.figure_log(lg, window, max_points=2000)
    rows = len(small["t"])
    assert rows <= 2 * 2000 + 20 and rows < n / 10  # 130 000 rows drawn as about 4 000
    assert small["t"][0] == lg["t"][0] and small["t"][-1] == lg["t"][-1]
    assert np.all(np.diff(small["t"]) >= 0)
    inside = (small["t"] >= window[0]) & (small["t"] <= window[1])
    assert inside.sum() >= 1000  # the zoom window keeps its own resolution
    for key in ("X_d", "q_d", "X", "q", "X_error", "q_error", "tau"):
        full = np.asarray(lg[key], dtype=np.float64)
        part = np.asarray(small[key], dtype=np.float64)
        np.testing.assert_array_equal(part.max(axis=0), full.max(axis=0), err_msg=key)  # every spike stays
        np.testing.assert_array_equal(part.min(axis=0), full.min(axis=0), err_msg=key)
        assert np.isin(part[:, 0], full[:, 0]).all(), key  # real samples, no interpolation
    np.testing.assert_array_equal(small["tau_mean"].max(axis=0), np.max([plots.moving_mean(lg["tau"][:, j], 100) for j in range(4)], axis=1))
    m = (lg["t"] >= window[0]) & (lg["t"] <= window[1])
    for key in ("X_error", "q_error"):
        e = np.asarray(lg[key], dtype=np.float64)
        rms = small.meta["figure"]["rms"][key]
        np.testing.assert_allclose(rms["all"], np.sqrt(np.mean(e**2, axis=0)), rtol=1e-12)
        np.testing.assert_allclose(rms["window"], np.sqrt(np.mean(e[m] ** 2, axis=0)), rtol=1e-12)
        joint = key == "q_error"
        for j in range(4):  # what the legends of Fig. 7-10 print: the whole log's, not the drawn rows'
            scale = 180.0 / np.pi if joint else plots.TO_MM_DEG[j]
            drawn = np.asarray(small[key][:, j], dtype=np.float64)
            assert plots._rms(small, joint, j, None, drawn) == pytest.approx(rms["all"][j] * scale, rel=1e-12)
            assert plots._rms(small, joint, j, window, drawn) == pytest.approx(rms["window"][j] * scale, rel=1e-12)
            assert plots._rms(lg, joint, j, None, e[:, j] * scale) == pytest.approx(rms["all"][j] * scale, rel=1e-12)
    assert len(small.arrays["X_d_path"]) <= 2 * plots.PATH_POINTS  # a stride of n // PATH_POINTS: up to twice


def test_a_log_written_before_the_errors_were_stored_still_loads_and_draws(tmp_path):
    # Old .npz logs hold X, X_true, q, q_true as float64 and no errors: the errors are derived.
    from veloce_rt import plots
    from veloce_rt.config import ControllerSpec, ScenarioSpec

    lg = experiments.run(ControllerSpec("pd"), scenario=ScenarioSpec("short", duration=0.3))
    old = {k: v for k, v in lg.arrays.items() if not k.endswith("_error")}
    old.update({k: lg[k] for k in experiments.LOG_DERIVED})
    runs.RunLog("old", lg.meta, old).save(tmp_path / "old.npz")
    back = experiments.RunLog.load(tmp_path / "old.npz")
    assert "X" in back.arrays and "X_error" not in back.arrays and "X_error" in back
    for measured, (desired, error) in experiments.LOG_DERIVED.items():
        np.testing.assert_array_equal(back[measured], lg[measured])
        np.testing.assert_array_equal(back[error], back[desired] - back[measured])
        np.testing.assert_allclose(back[error], lg[error], rtol=1e-6, atol=1e-12)
    paths = plots.paper_figures([back], tmp_path)
    assert len(paths) == 7 and all(p.stat().st_size > 10000 for p in paths)


def test_logs_are_compressed_float32_where_the_resolution_allows(tmp_path):
    from veloce_rt.config import ControllerSpec, ScenarioSpec

    lg = experiments.run(ControllerSpec("pd"), scenario=ScenarioSpec("short", duration=0.2))
    p = lg.save(tmp_path / "a.npz")
    with zipfile.ZipFile(p) as zf:
        assert all(i.compress_type == zipfile.ZIP_DEFLATED for i in zf.infolist())
    back = experiments.RunLog.load(p)
    for k in experiments.LOG_FLOAT32:
        assert back[k].dtype == np.float32, k
        np.testing.assert_allclose(back[k], lg[k], rtol=1e-6, atol=1e-6 * (np.abs(lg[k]).max() + 1e-30))
    for k in ("t", "X", "X_d", "X_true", "q", "q_d", "q_true", "iterations", "status"):
        assert back[k].dtype == np.asarray(lg[k]).dtype and back[k].dtype != np.float32, k
        np.testing.assert_array_equal(back[k], lg[k])
    with zipfile.ZipFile(p) as zf:  # the errors are stored, the measured values rebuilt on load
        assert {"X_error.npy", "q_true_error.npy", "X_d.npy"} <= set(zf.namelist())
        assert "X.npy" not in zf.namelist()
    raw = sum(np.asarray(lg[k]).nbytes for k in experiments.LOG_ARRAYS)
    assert p.stat().st_size < 0.6 * raw


def test_cli_log_every(tmp_path):
    out = tmp_path / "o"
    assert cli.main(["simulate", *FAST, "--log-every", "5", "--out", str(out), "--no-figures"]) == 0
    lg = experiments.RunLog.load(next((out / "logs").glob("*.npz")))
    assert lg.meta["log_every"] == 5 and lg["t"].shape == (100,)
    assert lg.meta["simulated_steps"] == 500


# --- 3. Strict input (the cases the issue found; the fuzzing is in test_properties.py) --------

X0 = vr.paper_scenario().sample(0.0)["X"]  # a regular pose (home is a parallel singularity)


@pytest.mark.parametrize(
    "call",
    [
        lambda m: m.inverse_kinematics(X0 + 1j),
        lambda m: m.jacobian(X0.astype(complex)),
        lambda m: m.forward_kinematics(m.inverse_kinematics(X0) + 0j),
        lambda m: m.energy(X0, np.zeros(4, complex)),
        lambda m: m.forward_dynamics(X0, np.zeros(4), np.zeros(4) + 1j),
    ],
)
def test_complex_arrays_are_refused(call):
    with pytest.raises(ValueError, match="complex"):
        call(vr.Veloce())


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: vr.Veloce().inverse_kinematics(["0.1", "0", "-0.6", "0"]), "X"),
        (lambda: vr.Veloce().inverse_kinematics(np.array([0, 0, -0.6, 0], dtype=object)), "X"),
        (lambda: vr.Veloce().inverse_kinematics([True, False, False, False]), "X"),
        (lambda: vr.PdSettings(kp="1.5"), "kp"),
        (lambda: vr.PdSettings(kp=True), "kp"),
        (lambda: vr.ExFastNmpcPd(lambda_="180"), "lambda_"),
        (lambda: vr.simulate(vr.PD(), vr.paper_scenario(), duration="1"), "duration"),
        (lambda: vr.simulate(vr.PD(), vr.paper_scenario(), duration=True), "duration"),
        (lambda: vr.paper_scenario().sample("0.5"), "t"),
        (lambda: vr.ExFastSettings(horizon=np.array(5.0)), "horizon"),
        (lambda: vr.Trajectory.point_to_point(vr.paper_scenario_waypoints()[:2], move_time="0.5"), "move_time"),
    ],
)
def test_strings_objects_and_bools_are_not_numbers(call, name):
    with pytest.raises((ValueError, TypeError)) as e:
        call()
    assert str(e.value).startswith(f"{name}:"), str(e.value)


def test_bools_still_work_where_a_bool_is_meant():
    s = vr.ExFastSettings(observer=False, restart=True)
    # s.observer is the nested ObserverSettings (1:1 with C++, docs/architecture.md); the flat
    # keyword observer= still sets its enabled, and the struct is truthy when enabled.
    assert s.observer.enabled is False and not s.observer and s.restart is True


@pytest.mark.parametrize("function", ["jdot_xdot", "energy", "joint_coriolis", "inverse_dynamics", "joint_dynamics"])
def test_a_finite_input_with_a_non_finite_result_is_an_error(function):
    m = vr.Veloce()
    args = {"inverse_dynamics": (X0, np.full(4, 1e300), np.zeros(4))}.get(function, (X0, np.full(4, 1e300)))
    # jdot_xdot and energy returned NaN/inf on main; the others must raise too (the model may
    # name the overflow a singularity), never hand back a non-finite result.
    with pytest.raises(ValueError, match="^Xd: too large" if function in ("jdot_xdot", "energy") else "^X"):
        getattr(m, function)(*args)


@pytest.mark.parametrize("make", [vr.PD, vr.ExFastNmpcPd, vr.NloptParameterizedNmpc, vr.ClassicalNmpc])
@pytest.mark.parametrize("t", [float("nan"), float("inf"), -float("inf")])
def test_a_non_finite_time_in_step_is_a_value_error(make, t):
    c = make()
    traj = vr.paper_scenario()
    q = traj.sample(0.0)["q"]
    with pytest.raises(ValueError, match="^t:"):
        c.step(q, np.zeros(4), traj, t)
    assert not c.faulted


@pytest.mark.parametrize("t", [float("nan"), float("inf"), "1"])
def test_trajectory_sample_refuses_a_non_finite_time(t):
    with pytest.raises(ValueError, match="^t:"):
        vr.paper_scenario().sample(t)


def test_compare_solvers_refuses_a_negative_duration():
    with pytest.raises(ValueError, match="duration_fast"):
        vr.compare_solvers(horizons=[1], algorithms=["LD_SLSQP"], duration_fast=-1)
    with pytest.raises(ValueError, match="run_classical"):
        vr.compare_solvers(horizons=[1], algorithms=["LD_SLSQP"], run_classical="yes")


def test_pd_of_a_string_says_it_expects_pd_settings():
    with pytest.raises(ValueError, match="expected a PdSettings"):
        vr.PD("x")
    with pytest.raises(ValueError, match="expected a ExFastSettings"):
        vr.ExFastNmpcPd("x")


BAD_VALUES = (-1, 0, -1e9, 1e12)


@pytest.mark.parametrize("cls", [vr.ExFastSettings, vr.PdSettings, vr.NloptNmpcSettings, vr.ClassicalNmpcSettings])
def test_every_validation_message_names_the_python_keyword(cls):
    """The issue counted 139 messages naming the C++ field (parameterization.lambda); each
    rejected keyword's message must start with the keyword itself."""
    names = set(cls.field_names)
    checked = 0
    for name in cls.field_names:
        current = getattr(cls(), name)
        if isinstance(current, (bool, str)):
            continue
        for bad in BAD_VALUES:
            value = np.full(4, float(bad)) if isinstance(current, np.ndarray) else (int(bad) if isinstance(current, int) else float(bad))
            try:
                cls(**{name: value})
            except ValueError as e:
                first = str(e).split(" ", 1)[0].rstrip(":")
                assert first in names, f"{cls.__name__}({name}={value!r}): {e}"
                assert "." not in first, str(e)
                checked += 1
    assert checked >= 10
    with pytest.raises(ValueError, match=r"^lambda_ must"):
        vr.ExFastNmpcPd(lambda_=-1)


def test_the_log_keeps_velocity_and_torques_as_float32_and_poses_as_float64():
    # 193 B a logged row (docs/experiments.md, "Memory"); the metrics stay double.
    r = vr.simulate(vr.PD(), vr.paper_scenario(), duration=0.01)
    for name in ("qd", "tau", "tau_applied", "compute_us", "cost", "X_error", "X_true_error", "q_error", "q_true_error"):
        assert getattr(r, name).dtype == np.float32, name
    for name in ("t", "X", "X_true", "X_d", "q", "q_true", "q_d"):
        assert getattr(r, name).dtype == np.float64, name
    assert r.metrics()["max_abs_torque_nm"] == pytest.approx(float(np.max(np.abs(r.tau))), rel=1e-6)


@pytest.mark.parametrize(
    "a",
    [np.array('{"name": "ü"}'), np.arange(10, dtype=np.int32), np.zeros((0, 4)), np.array([True, False]),
     np.arange(20, dtype=np.float32).reshape(5, 4), np.arange(28.0).reshape(7, 4)[::2]],
    ids=["0-d str", "int32", "empty", "bool", "float32", "strided"],
)  # fmt: skip
def test_write_npy_round_trips_through_np_load(a, tmp_path):
    p = tmp_path / "a.npy"
    with open(p, "wb") as f:
        runs.write_npy(f, a)
    b = np.load(p, allow_pickle=False)
    assert b.dtype == a.dtype and b.shape == a.shape and np.array_equal(a, b)


def test_saving_a_log_copies_no_array_whole(tmp_path):
    # np.lib.format.write_array into a zip member peaked at ~3x the array; write_npy streams.
    import tracemalloc

    lg = runs.RunLog("big", {"name": "big"}, {"X": np.random.default_rng(0).random((500_000, 4))})  # 16 MB
    tracemalloc.start()
    try:
        lg.save(tmp_path / "big.npz")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 4e6, peak
    np.testing.assert_array_equal(runs.RunLog.load(tmp_path / "big.npz")["X"], lg["X"])


# --- Reliability, round two -----------------------------------------------------------------
# --- 1. only a regular file is replaced: a symlink's target is written, a device straight through


def test_write_text_through_a_symlink_keeps_the_link_and_updates_its_target(tmp_path):
    target = tmp_path / "real" / "t.json"
    target.parent.mkdir()
    target.write_text("earlier")
    link = tmp_path / "link.json"
    link.symlink_to(Path("real") / "t.json")  # relative: resolved from the link's directory
    atomic.write_text(link, "new")
    assert link.is_symlink() and os.readlink(link) == str(Path("real") / "t.json")
    assert target.read_text() == "new"
    assert not [p for p in target.parent.iterdir() if p.name.endswith(".tmp")]
    dangling = tmp_path / "dangling.json"
    dangling.symlink_to(tmp_path / "created.json")
    atomic.write_text(dangling, "made")
    assert dangling.is_symlink() and (tmp_path / "created.json").read_text() == "made"
    loop = tmp_path / "loop.json"
    loop.symlink_to(loop)
    with pytest.raises(OSError):
        atomic.write_text(loop, "x")
    assert loop.is_symlink()


def test_write_text_into_a_fifo_goes_to_its_reader(tmp_path):
    import stat
    import threading

    fifo = tmp_path / "out.fifo"
    os.mkfifo(fifo)
    received = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_text()))
    reader.start()
    atomic.write_json(fifo, {"fifo": True})
    reader.join(timeout=10)
    assert received == ['{\n  "fifo": true\n}\n']
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert [p.name for p in tmp_path.iterdir()] == ["out.fifo"]


def test_dev_null_stays_a_character_device_and_dev_full_is_a_write_error():
    import stat

    assert stat.S_ISCHR(os.lstat("/dev/null").st_mode)
    atomic.write_text("/dev/null", "discarded")
    assert stat.S_ISCHR(os.lstat("/dev/null").st_mode)
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full here")
    with pytest.raises(OSError) as e:
        atomic.write_text("/dev/full", "x")
    assert e.value.errno == errno.ENOSPC and e.value.filename == "/dev/full"
    assert stat.S_ISCHR(os.lstat("/dev/full").st_mode)


def test_the_harness_binary_writes_devices_through_and_reports_dev_full(tmp_path):
    import stat

    from veloce_rt import harness

    exe = str(harness.find_binary())
    fast = ["--controller", "pd", "--priority", "0", "--cpu-dma-latency", "-1", "--duration-s", "0.05", "--quiet"]
    assert subprocess.run([exe, *fast, "--json", "/dev/null"]).returncode == 0
    assert stat.S_ISCHR(os.lstat("/dev/null").st_mode)
    if os.path.exists("/dev/full"):
        proc = subprocess.run([exe, *fast, "--json", "/dev/full"], capture_output=True, text=True)
        assert proc.returncode == harness.EXIT_RUNTIME_ERROR, proc.stderr
        assert "--json /dev/full: write failed (No space left on device)" in proc.stderr
        assert stat.S_ISCHR(os.lstat("/dev/full").st_mode)
    target = tmp_path / "report.json"
    target.write_text("earlier")
    (tmp_path / "link.json").symlink_to("report.json")
    assert subprocess.run([exe, *fast, "--json", str(tmp_path / "link.json")]).returncode == 0
    assert (tmp_path / "link.json").is_symlink()
    assert json.loads(target.read_text())["cycles"]["executed"] == 500



def test_harness_run_with_a_device_or_fifo_as_json_path_returns_the_report_and_writes_it_through(tmp_path):
    import stat
    import threading

    from veloce_rt import harness

    report = harness.run("pd", cycles=10, priority=0, json_path="/dev/null")
    assert report["cycles"]["executed"] == 10 and stat.S_ISCHR(os.lstat("/dev/null").st_mode)
    fifo = tmp_path / "report.fifo"
    os.mkfifo(fifo)
    received = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_text()))
    reader.start()
    report = harness.run("pd", cycles=10, priority=0, json_path=fifo)
    reader.join(timeout=30)
    assert json.loads(received[0]) == report and stat.S_ISFIFO(os.lstat(fifo).st_mode)
    with pytest.raises(ValueError, match="json_path and dump name the same file"):
        harness.run("pd", cycles=10, priority=0, json_path="/dev/null", dump="/dev/null")

# --- 2. a run whose controller faulted is not reported as a success ----------------------------

FAULTING = ["--controller", "pd", "--set", "max_joint_velocity=0.001", "--scenario", "short", "--duration", "0.5",
            "--no-progress"]  # fmt: skip


def _short_trajectory():
    from veloce_rt.config import ScenarioSpec

    return ScenarioSpec("short").build()


def test_sim_result_records_the_first_fault_and_counts_the_steps():
    r = vr.simulate(vr.PD(max_joint_velocity=0.001), _short_trajectory(), duration=0.5)
    status = np.asarray(r.status)
    fault = int(vr.ControllerStatus.FAULT)
    first = int(np.argmax(status == fault))
    assert r.faulted and r.error == "" and not r.tripped
    assert r.fault_time == pytest.approx(float(r.t[first]), abs=0.0)
    assert f"(step {first})" in r.fault_reason and f"{int(np.sum(status == fault))} of 5000 steps" in r.fault_reason
    m = r.metrics()
    assert m["faulted"] is True and m["fault_steps"] == int(np.sum(status == fault)) > 4000
    assert r.step_statistics()["status_counts"]["FAULT"] == m["fault_steps"]
    ok = vr.simulate(vr.PD(), _short_trajectory(), duration=0.5)
    assert not ok.faulted and ok.fault_time is None and ok.fault_reason == ""
    assert ok.metrics()["fault_steps"] == 0 and ok.metrics()["faulted"] is False


def test_simulate_with_a_faulting_controller_warns_and_exits_5(tmp_path, capsys):
    out = tmp_path / "sim"
    assert _run(["simulate", *FAULTING, "--out", str(out), "--no-figures"]) == cli.EXIT_FAULTED
    captured = capsys.readouterr()
    lines = [ln for ln in captured.err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("veloce-rt simulate: warning: the controller of ") and "faulted" in lines[0]
    assert "controller fault at t = " in lines[0]
    header = next(ln for ln in captured.out.splitlines() if ln.startswith("| controller"))
    assert header.rstrip().endswith("| faults |")
    (row,) = json.loads((out / "simulate.json").read_text())["rows"]
    assert row["fault_steps"] > 4000 and row["fault_time"] > 0 and "controller fault" in row["fault_reason"]
    assert "| faults |" in (out / "simulate.md").read_text()
    assert (out / "manifest.json").is_file()  # the outputs are written all the same


def test_compare_names_the_faulted_run_only_and_exits_5(capsys):
    argv = ["compare", "pd", "pd:max_joint_velocity=0.001,label='slow limit'", "--scenario", "short", "--duration", "0.2",
            "--no-progress"]  # fmt: skip
    assert _run(argv) == cli.EXIT_FAULTED
    captured = capsys.readouterr()
    lines = [ln for ln in captured.err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "the controller of slow limit faulted" in lines[0], captured.err
    rows = [ln for ln in captured.out.splitlines() if ln.startswith("| ") and not ln.startswith("| controller")]
    assert rows[0].rstrip().endswith("| 0 |") and not rows[1].rstrip().endswith("| 0 |")


def test_a_run_without_fault_still_exits_0_with_a_zero_faults_column(capsys):
    assert _run(["simulate", *FAST]) == cli.EXIT_OK
    captured = capsys.readouterr()
    assert "warning" not in captured.err
    row = next(ln for ln in captured.out.splitlines() if ln.startswith("| ") and not ln.startswith("| controller"))
    assert row.rstrip().endswith("| 0 |")


# --- 3. input silently ignored or dropped is an error ------------------------------------------


@pytest.mark.parametrize(
    "argv, message",
    [
        (["simulate", *FAST, "--plant", "period=0"], "period must be positive"),
        (["simulate", "--controller", "pd", "--waypoints", "", "--duration", "0.05", "--no-progress"], "--waypoints: no waypoints given"),
        (["simulate", "--controller", "pd", "--waypoints", " ; ", "--duration", "0.05", "--no-progress"], "--waypoints: no waypoints given"),
        (["simulate", *FAST, "--waypoints", "0,0,-580,0; 0,0,-625,0"], "--scenario short and --waypoints: give one or the other"),
        (["simulate", *FAST, "--out", ""], "--out: empty path"),
        (["compare", "pd", "--scenario", "short", "--duration", "0.05", "--no-progress", "--out", ""], "--out: empty path"),
        (["bench", "--horizons", "1", "--duration", "0.05", "--no-progress", "--out", ""], "--out: empty path"),
        (["sweep", "--param", "plant.payload_mass=0,0.1", "--no-progress", "--out", ""], "--out: empty path"),
        (["reproduce", "--quick", "--no-progress", "--out", ""], "--out: empty path"),
        (["harness", "--controller", "pd", "--priority", "0", "--duration-s", "0.05", "--cycles", "10"],
         "give --cycles or --duration-s, not both"),
    ],
)  # fmt: skip
def test_input_that_was_dropped_is_a_one_line_error(argv, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)  # an empty --out used to write here
    assert _run(argv) == cli.EXIT_ERROR
    line = _one_line_error(capsys)
    assert message in line, line
    assert list(tmp_path.iterdir()) == []


def test_a_plant_option_of_zero_is_used_not_dropped(capsys):
    # encoder_counts_per_rev=0 (exact angles) was dropped with every other falsy value.
    assert _run(["simulate", *FAST, "--plant", "encoder_counts_per_rev=0"]) == cli.EXIT_OK
    exact = capsys.readouterr().out
    assert _run(["simulate", *FAST]) == cli.EXIT_OK
    assert "plant: default plant, encoder_counts_per_rev=0\n" in exact
    assert "encoder_counts_per_rev" not in capsys.readouterr().out


def test_bench_horizons_with_an_empty_item_is_refused(capsys):
    assert _run(["bench", "--horizons", "1,,5", "--duration", "0.05", "--no-progress"]) == cli.EXIT_USAGE
    assert "expected integers separated by commas (no empty item), got '1,,5'" in capsys.readouterr().err
    assert cli.int_list("1, 5") == [1, 5]


def _toml(tmp_path, text):
    path = tmp_path / "exp.toml"
    path.write_text(text)
    return str(path)


def test_simulate_refuses_a_config_with_two_controllers_unless_one_is_chosen(tmp_path, capsys):
    cfg = _toml(tmp_path, '[scenario]\npreset = "short"\nduration = 0.05\n[[controllers]]\nkind = "pd"\n'
                          '[[controllers]]\nkind = "pd_observer"\n')  # fmt: skip
    assert _run(["simulate", "--config", cfg, "--no-progress"]) == cli.EXIT_ERROR
    assert "2 [[controllers]] tables, simulate runs one; use veloce-rt compare" in _one_line_error(capsys)
    assert _run(["simulate", "--config", cfg, "--controller", "pd", "--no-progress"]) == cli.EXIT_OK
    assert _run(["compare", "--config", cfg, "--no-progress"]) == cli.EXIT_OK


def test_a_scenario_with_a_preset_and_waypoints_is_refused(tmp_path, capsys):
    from veloce_rt.config import ScenarioSpec

    waypoints = "waypoints_mm_deg = [[0, 0, -580, 0], [0, 0, -625, 0]]\nduration = 0.05\n"
    cfg = _toml(tmp_path, f'[scenario]\npreset = "short"\n{waypoints}[controller]\nkind = "pd"\n')
    assert _run(["simulate", "--config", cfg, "--no-progress"]) == cli.EXIT_ERROR
    assert "[scenario]: preset 'short' and waypoints_mm_deg: give one or the other" in _one_line_error(capsys)
    custom = _toml(tmp_path, f'[scenario]\npreset = "custom"\n{waypoints}[controller]\nkind = "pd"\n')
    assert _run(["simulate", "--config", custom, "--no-progress"]) == cli.EXIT_OK
    bare = _toml(tmp_path, f'[scenario]\n{waypoints}[controller]\nkind = "pd"\n')
    assert _run(["simulate", "--config", bare, "--no-progress"]) == cli.EXIT_OK
    with pytest.raises(ValueError, match="preset 'short' and waypoints_mm_deg"):
        ScenarioSpec("short", [[0, 0, -580, 0], [0, 0, -625, 0]])
    assert ScenarioSpec(waypoints_mm_deg=[[0, 0, -580, 0], [0, 0, -625, 0]]).preset == "custom"


def test_the_harness_refuses_one_path_for_the_report_and_the_dump(tmp_path):
    from veloce_rt import harness

    same = tmp_path / "x.csv"
    with pytest.raises(ValueError, match="json_path and dump name the same file"):
        harness.run("pd", cycles=10, priority=0, json_path=same, dump=same)
    assert not same.exists()
    exe = str(harness.find_binary())
    proc = subprocess.run([exe, "--controller", "pd", "--priority", "0", "--cycles", "10", "--dump", str(same), "--json",
                           str(same)], capture_output=True, text=True)  # fmt: skip
    assert proc.returncode == harness.EXIT_BAD_ARGUMENTS and "--json and --dump name the same file" in proc.stderr
    assert not same.exists()


def test_harness_run_refuses_a_duration_and_a_cycle_count_together():
    from veloce_rt import harness

    with pytest.raises(ValueError, match="give duration_s or cycles, not both"):
        harness.run(duration_s=0.05, cycles=10, priority=0)
    with pytest.raises(ValueError, match="give duration_s or cycles, not both"):
        harness.build_args("pd", 0.05, cycles=10)
    assert harness.run("pd", cycles=10, priority=0)["cycles"]["executed"] == 10
    assert "--duration-s" in harness.build_args("pd")  # neither: the default second
    with pytest.raises(ValueError, match="out: empty path"):
        harness.sweep("horizon=1", out="", priority=0)


def test_atomic_writes_refuse_an_empty_path(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError, match="empty path"):
        atomic.write_text("", "x")
    assert list(tmp_path.iterdir()) == []


# --- 4. a scalar setting is a scalar -------------------------------------------------------------


@pytest.mark.parametrize(
    "make, name",
    [
        (lambda v: vr.PD(kp=v), "kp"),
        (lambda v: vr.VeloceParams(plate_mass=v), "plate_mass"),
        (lambda v: vr.PlantOptions(payload_mass=v), "payload_mass"),
        (lambda v: vr.Plant(payload_mass=v), "payload_mass"),
        (lambda v: vr.paper_scenario().sample(v), "t"),
    ],
)
@pytest.mark.parametrize("one", [[0.1], (0.1,), np.array([0.1]), np.array([[0.1]])], ids=["list", "tuple", "array1", "array11"])
def test_a_one_element_sequence_is_not_a_scalar(make, name, one):
    with pytest.raises(ValueError, match=f"^{name}: expected a number"):
        make(one)


@pytest.mark.parametrize("scalar", [0.1, 1, np.float64(0.1), np.float32(0.1), np.int64(1), np.array(0.1)],
                         ids=["float", "int", "f64", "f32", "i64", "0d"])  # fmt: skip
def test_numpy_scalars_and_0d_arrays_stay_accepted(scalar):
    assert vr.PD(kp=scalar).settings.kp == pytest.approx(float(scalar))
    assert vr.VeloceParams(plate_mass=scalar).plate_mass == pytest.approx(float(scalar))
    vr.paper_scenario().sample(scalar)


def test_every_float_int_and_bool_setting_of_exfast_refuses_a_one_element_list():
    cls = vr.ExFastSettings
    defaults = vr.ExFastSettings().to_dict()
    checked = 0
    for name in cls.field_names:
        value = defaults[name]
        if isinstance(value, (bool, int, float)) and not isinstance(value, np.ndarray):
            with pytest.raises(ValueError, match=f"{name}"):
                vr.ExFastNmpcPd(**{name: [value]})
            checked += 1
    assert checked > 10


# --- 6. internal errors (exit 70) on bad input -------------------------------------------------


def test_a_toml_nested_thousands_deep_is_a_one_line_error(tmp_path, capsys):
    from veloce_rt import config

    p = tmp_path / "deep.toml"
    p.write_text("x = " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(ValueError, match="nested"):
        config.load_toml(p)
    assert _run(["simulate", "--config", str(p), "--no-progress"]) == cli.EXIT_ERROR
    assert "nested" in _one_line_error(capsys)


@pytest.mark.parametrize("closed", [True, False], ids=["closed", "unterminated"])
def test_a_controller_setting_nested_thousands_deep_is_a_one_line_error(closed, capsys):
    value = "[" * 5000 + ("]" * 5000 if closed else "")
    assert _run(["simulate", "--controller", f"pd:kp={value}", *FAST[2:]]) == cli.EXIT_ERROR
    line = _one_line_error(capsys)
    assert "kp" in line or "nested" in line, line


@pytest.mark.parametrize("bad", [None, 5, ["pd"]])
def test_parse_controller_of_a_non_string_is_a_type_error(bad):
    from veloce_rt import config

    with pytest.raises(TypeError, match="controller"):
        config.parse_controller(bad)


def test_plot_of_a_log_whose_columns_differ_in_length_is_a_one_line_error(complete_dir, tmp_path, capsys):
    out = _copy(complete_dir, tmp_path / "ragged")
    (log_path,) = (out / "logs").glob("*.npz")
    log = runs.RunLog.load(log_path)
    log.arrays["tau"] = log.arrays["tau"][:-3]
    log.save(log_path)
    with pytest.raises(ValueError, match="differ in length"):
        runs.RunLog.load(log_path)
    assert _run(["plot", str(out)]) == cli.EXIT_ERROR
    assert "differ in length" in _one_line_error(capsys)


def test_harness_run_bad_settings_binary_and_timeout_name_the_argument(tmp_path):
    from veloce_rt import harness

    with pytest.raises(TypeError, match="settings"):
        harness.run("pd", settings="horizon=5", priority=0)
    with pytest.raises(ValueError, match="binary"):
        harness.run("pd", binary="/nonexistent", priority=0)
    with pytest.raises(ValueError, match="binary"):
        harness.run("pd", binary=tmp_path, priority=0)  # a directory
    for bad in (0, -1.0, float("nan"), "1"):
        with pytest.raises(ValueError, match="timeout"):
            harness.run("pd", timeout=bad, priority=0)
    try:
        exe = harness.find_binary()
    except Exception:
        pytest.skip("veloce-rt-harness is not built")
    with pytest.raises(ValueError, match=r"timeout=0\.001"):
        harness.run("pd", binary=exe, timeout=0.001, priority=0, duration_s=2.0)


# --- 7. errors that name the argument that is wrong ------------------------------------------


X_HOME = np.array([0.0, 0.0, -0.575, 0.0])


def test_inverse_dynamics_blames_xd_or_xdd_not_the_pose():
    model = vr.Veloce()
    X = np.array([0.1, 0.1, -0.575, np.radians(30)])
    with pytest.raises(ValueError, match=r"^Xd: too large"):
        model.inverse_dynamics(X, np.full(4, 1e308), np.zeros(4))
    with pytest.raises(ValueError, match=r"^Xdd: too large"):
        model.inverse_dynamics(X, np.zeros(4), np.full(4, 1e308))
    with pytest.raises(ValueError, match=r"^X: "):
        model.inverse_dynamics([0, 0, -2.0, 0], np.zeros(4), np.zeros(4))


def test_forward_kinematics_blames_an_unreachable_guess():
    model = vr.Veloce()
    q = model.inverse_kinematics(X_HOME)
    with pytest.raises(ValueError, match=r"^guess: "):
        model.forward_kinematics(q, guess=np.full(4, 1e308))
    assert np.allclose(model.forward_kinematics(q, guess=X_HOME), X_HOME)


def test_a_high_observer_damping_blames_the_damping():
    with pytest.raises(ValueError, match="observer_damping|observer.damping") as e:
        vr.ExFastNmpcPd(observer_damping=1e3)
    assert "damping is too high" in str(e.value)
    with pytest.raises(ValueError, match="bandwidth_hz is too high for the period"):
        vr.ExFastNmpcPd(period=1e-2)


@pytest.mark.parametrize("name", ["plate_mass", "forearm_mass", "payload_mass", "actuator_inertia", "arm_length",
                                  "gravity", "upper_offset"])  # fmt: skip
def test_a_huge_robot_parameter_is_refused_where_it_is_set(name):
    with pytest.raises(ValueError, match=name):
        vr.VeloceParams(**{name: 1e308})


# --- 8. plot does not trust its manifest -----------------------------------------------------


def _edit_manifest(out: Path, edit) -> None:
    m = json.loads((out / "manifest.json").read_text())
    edit(m)
    (out / "manifest.json").write_text(json.dumps(m))


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda m: m.update(runs=[]), "lists no runs"),
        (lambda m: m["runs"][0].update(file="/etc/passwd"), "outside the result directory"),
        (lambda m: m["runs"][0].update(file="../../x.npz"), "outside the result directory"),
        (lambda m: m.update(runs="logs/a.npz"), "not a list"),
        (lambda m: m.update(main_runs=["../../x"]), "main_runs"),
    ],
    ids=["empty", "absolute", "dotdot", "not-a-list", "main-runs"],
)
def test_plot_refuses_a_manifest_listing_no_runs_or_files_outside(edit, message, complete_dir, tmp_path, capsys):
    out = _copy(complete_dir, tmp_path / "m")
    _edit_manifest(out, edit)
    assert _run(["plot", str(out)]) == cli.EXIT_ERROR
    assert message in _one_line_error(capsys)


def test_plot_refuses_a_listed_file_that_is_not_a_log(complete_dir, tmp_path, capsys):
    out = _copy(complete_dir, tmp_path / "notlog")
    (out / "logs" / "fake.npz").write_text("not a log")
    _edit_manifest(out, lambda m: m["runs"][0].update(file="logs/fake.npz"))
    assert _run(["plot", str(out)]) == cli.EXIT_ERROR
    assert "not a veloce-rt run log" in _one_line_error(capsys)


def test_plot_draws_a_log_with_nan_and_inf_after_one_warning_line(complete_dir, tmp_path, capsys):
    out = _copy(complete_dir, tmp_path / "nonfinite")
    (log_path,) = (out / "logs").glob("*.npz")
    log = runs.RunLog.load(log_path)
    log.arrays["X_error"][5:50] = np.nan
    log.arrays["tau"][10:20] = np.inf
    log.save(log_path)
    capsys.readouterr()
    assert _run(["plot", str(out)]) == cli.EXIT_OK
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "warning: non-finite values" in lines[0] and "tau" in lines[0], lines


# --- 3. every numeric setting has a range the arithmetic survives ------------------------------

#: Large finite values (and a tiny and a negative one): each is refused where it is set, with
#: the field's name, or a short closed loop on it stays finite or ends in a clear fault or error.
SWEEP_FLOATS = (1e308, 1e150, 1e30, 1e-300, -1e308)
SWEEP_INTS = (2**62, 2**31, -(2**31))
SWEEP_STEPS = 300  # 30 ms at 10 kHz


def _sweep_makers():
    """(settings class, kw -> (controller, plant or None)): every settings struct, run in closed
    loop as itself (controllers) or under the PD (the plant and the robot)."""
    yield vr.PdSettings, lambda kw: (vr.PD(**kw), None)
    yield vr.PdFeedforwardSettings, lambda kw: (vr.PDFeedforward(**kw), None)
    yield vr.ExFastSettings, lambda kw: (vr.ExFastNmpcPd(**kw), None)
    yield vr.PlantOptions, lambda kw: (vr.PD(), vr.Plant(**kw))
    yield vr.VeloceParams, lambda kw: (vr.PD(), vr.Plant(vr.VeloceParams(**kw)))
    if hasattr(vr, "ClassicalNmpc"):
        yield vr.ClassicalNmpcSettings, lambda kw: (vr.ClassicalNmpc(**kw), None)
    if hasattr(vr, "NloptParameterizedNmpc"):
        yield vr.NloptParameterizedNmpcSettings, lambda kw: (vr.NloptParameterizedNmpc(**kw), None)


def _sweep_cases():
    for cls, make in _sweep_makers():
        for leaf in cls.schema():
            values = {"float": SWEEP_FLOATS, "vec4": SWEEP_FLOATS, "float4": SWEEP_FLOATS, "int": SWEEP_INTS}
            for v in values.get(leaf["type"], ()):
                yield pytest.param(make, leaf["keyword"], v, id=f"{cls.__name__}.{leaf['keyword']}={v:g}")


def _outcome(make, name, value):
    """None when the setting is handled (refused by name, or a finite run / a clear fault or
    error); else what went wrong."""
    try:
        controller, plant = make({name: value})
    except (ValueError, TypeError, OverflowError) as e:
        return None if name in str(e) else f"refused without naming {name}: {e}"
    try:
        r = vr.simulate(controller, vr.paper_scenario(), plant=plant, duration=SWEEP_STEPS * 1e-4)
    except ValueError as e:  # a clear refusal of the combination (a period the plant does not share)
        return None if str(e) else "an empty ValueError"
    if r.error or r.faulted:  # stopped early or a controller fault: said, not a NaN passed on
        return None if (r.error or r.fault_reason) else "a fault without a reason"
    bad = [k for k in ("X_true", "qd", "tau", "tau_applied") if not np.isfinite(getattr(r, k)).all()]
    if not all(np.isfinite(v) for v in r.metrics().values() if isinstance(v, float)):
        bad.append("metrics")
    return f"accepted, and the run's {', '.join(bad)} are not finite" if bad else None


@pytest.mark.parametrize("make, name, value", list(_sweep_cases()))
def test_a_large_finite_setting_is_refused_by_name_or_survived(make, name, value):
    assert _outcome(make, name, value) is None


def test_the_velocity_filter_of_1e308_is_refused_not_a_nan():
    with pytest.raises(ValueError, match="velocity_filter_hz"):
        vr.PlantOptions(velocity_filter_hz=1e308)
    plant = vr.Plant(velocity_filter_hz=5000.0)  # the Nyquist rate of 10 kHz, the highest accepted
    plant.reset(vr.Veloce().home_pose())
    for _ in range(200):
        plant.step(np.ones(4))
    assert np.isfinite(plant.qd).all()


@pytest.mark.parametrize("make", [vr.ExFastNmpcPd, vr.ClassicalNmpc], ids=["exfast", "classical"])
@pytest.mark.parametrize("period", [1e-300, 1.0, 1e308])
def test_a_controller_period_outside_the_plants_range_is_refused_by_name(make, period):
    with pytest.raises(ValueError, match="period must lie in"):
        make(period=period)


# --- the re-audit of round two (scripts/audit.py, docs/reliability.md) -------------------------


@pytest.mark.parametrize("make", [lambda: vr.pick_and_place(1e308), lambda: vr.pick_and_place(0.5, dwell=1e308),
                                  lambda: vr.Trajectory.point_to_point([[0, 0, -0.58, 0], [0, 0, -0.6, 0], [0, 0, -0.59, 0]], 1e308)],
                         ids=["move_time", "dwell", "point_to_point"])  # fmt: skip
def test_a_trajectory_whose_duration_is_not_finite_is_refused(make):
    """Each timing finite, their sum not: the trajectory lasted inf s (a run to its end never ends)."""
    with pytest.raises(ValueError, match="move_time: the trajectory's duration"):
        make()


@pytest.mark.parametrize("call, name", [
    (lambda: vr.pick_and_place(True), "move_time"), (lambda: vr.pick_and_place([0.5]), "move_time"),
    (lambda: vr.pick_and_place(0.5, cycles=2.0), "cycles"), (lambda: vr.pick_and_place(0.5, width="0.2"), "width"),
    (lambda: vr.contour_scenario(laps=True), "laps"), (lambda: vr.contour_scenario(lap_time=[4.0]), "lap_time"),
    (lambda: vr.contour_scenario(samples_per_lap=10**12), "samples_per_lap"),
])  # fmt: skip
def test_the_scenarios_refuse_a_bool_a_list_or_a_string_by_name(call, name):
    with pytest.raises(ValueError, match=f"^{name}:|\\({name}|{name}: "):
        call()
    assert vr.pick_and_place(np.float32(0.5), cycles=np.int64(2)).duration == pytest.approx(12 * (0.5 + 0.05))


@pytest.mark.parametrize("call, what", [
    (lambda: config.parse_waypoints(None, "--waypoints"), "--waypoints"),
    (lambda: config.parse_waypoints(5), "waypoints"),
    (lambda: config.parse_assignments("kp=1", "--set"), "--set"),
    (lambda: config.parse_assignments([5], "--plant"), "--plant"),
])  # fmt: skip
def test_the_config_parsers_refuse_what_is_not_text_by_name(call, what):
    """An AttributeError before (None.strip()); a bare string read character by character."""
    with pytest.raises(TypeError, match=f"^{what}: expected"):
        call()
    with pytest.raises(ValueError, match="^--waypoints: cannot read 'a'"):
        config.parse_waypoints("a", "--waypoints")


@pytest.mark.parametrize("kwargs, name", [({"duration_s": 1e300}, "duration_s"), ({"cycles": 10**12}, "cycles")])
def test_harness_run_of_an_absurd_length_is_the_binarys_value_error_not_an_overflow(kwargs, name):
    """The default timeout (the run's length plus a minute) overflowed subprocess's timeout."""
    with pytest.raises(ValueError, match="cycles; at most"):
        vr_harness.run(priority=0, **kwargs)


def test_harness_run_with_a_timeout_past_what_subprocess_takes_runs():
    report = vr_harness.run("pd", duration_s=0.01, priority=0, timeout=1e300)
    assert report["cycles"]["counted"] > 0


@pytest.mark.parametrize("name, where", [("json_path", "dir"), ("json_path", "missing"), ("dump", "dir"),
                                         ("dump", "missing"), ("json_path", "empty")])  # fmt: skip
def test_harness_run_refuses_an_output_it_cannot_write_by_name_before_the_run(name, where, tmp_path):
    """A directory or a missing folder was the binary's exit 1 after the run: a HarnessError."""
    path = {"dir": tmp_path, "missing": tmp_path / "no" / "x.csv", "empty": ""}[where]
    with pytest.raises(ValueError, match=f"^{name} "):
        vr_harness.run("pd", duration_s=0.01, priority=0, **{name: path})
    with pytest.raises(TypeError, match=f"^{name} must be a path"):
        vr_harness.run("pd", duration_s=0.01, priority=0, **{name: 5})


def test_harness_run_messages_start_with_the_keyword_not_error():
    with pytest.raises(ValueError, match=r"^period_us must lie in \[10, 1000000\]"):
        vr_harness.run("pd", duration_s=0.01, priority=0, period_us=9)


def test_a_robot_whose_home_pose_is_out_of_reach_blames_params_not_x():
    """Plant(params=...) said "X: pose is out of reach": X is no argument of the constructor."""
    with pytest.raises(ValueError, match="^params: the robot's home pose is not a regular pose with these parameters: "
                                         "X: pose is out of reach"):  # fmt: skip
        vr.Plant(params=vr.VeloceParams(upper_offset=-1.0))


def test_a_trajectory_the_plants_robot_cannot_reach_blames_the_trajectory_not_x():
    plant = vr.Plant(params=vr.VeloceParams(arm_length=0.001))  # its home pose is fine, the paper's start is not
    with pytest.raises(ValueError, match="^trajectory: its start pose cannot be reached by the plant's robot"):
        vr.simulate(vr.PD(), vr.paper_scenario(), plant, duration=0.01)


def test_plot_of_an_empty_directory_name_is_refused_not_the_current_folder(complete_dir, monkeypatch, capsys):
    """`veloce-rt plot ''` redrew the current folder (Path('') is '.'), as --out '' once wrote there."""
    monkeypatch.chdir(complete_dir)  # a valid result directory: '' would have redrawn it
    assert _run(["plot", ""]) == cli.EXIT_ERROR
    assert "the result directory is empty" in _one_line_error(capsys)


@pytest.mark.parametrize("step, match", [(True, "^step: expected an array of numbers"), (1e308, "^step: .* is longer than the trajectory"),
                                         (30.0, "^step: 30 s is longer than the trajectory")])  # fmt: skip
def test_peak_acceleration_refuses_a_bool_or_a_step_longer_than_the_trajectory(step, match):
    """Both gave 0 g: True was a step of 1 s, and a step past the end sampled the two ends at rest."""
    with pytest.raises(ValueError, match=match):
        vr.peak_acceleration_g(vr.paper_scenario(), step)
    assert vr.peak_acceleration_g(vr.pick_and_place(0.3), 1e-3) > 0.5
