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
from veloce_rt import atomic, cli, comparison, config, resultdir, runs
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
    assert _run(argv) == cli.EXIT_OUTPUT  # an output that cannot be written (docs/experiments.md, "Exit codes")
    line = _one_line_error(capsys)
    assert "is a file, not a directory" in line and "--out" in line
    assert f.read_text() == "keep me"


def test_out_below_an_existing_file_is_one_line(tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("x")
    assert _run(["simulate", *FAST, "--out", str(f / "sub")]) == cli.EXIT_OUTPUT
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
    assert (out / resultdir.INCOMPLETE).exists()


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
    assert r.returncode == cli.EXIT_OUTPUT
    assert "Traceback" not in r.stderr and r.stderr.strip().count("\n") == 0, r.stderr


# --- 2. Atomic outputs, complete directories ---------------------------------------------------


def test_a_complete_directory_has_its_manifest_and_no_temporary_files(complete_dir):
    assert (complete_dir / "manifest.json").exists()
    assert not (complete_dir / resultdir.INCOMPLETE).exists()
    assert not list(complete_dir.rglob("*.tmp"))
    resultdir.check_complete(complete_dir)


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
    assert "interrupted" in (out / resultdir.INCOMPLETE).read_text()
    assert list((out / "logs").glob("*.npz")), "the logs written before Ctrl-C are there, marked incomplete"
    assert _run(["plot", str(out)]) == cli.EXIT_ERROR
    assert "incomplete" in _one_line_error(capsys)


def vr_scenario_short():
    from veloce_rt.config import ScenarioSpec

    return ScenarioSpec("short", duration=0.05)


def test_a_new_run_into_an_old_directory_replaces_the_marker(complete_dir, tmp_path):
    out = _copy(complete_dir, tmp_path / "d")
    resultdir.mark_incomplete(out, "test")
    assert cli.main(["simulate", *FAST, "--out", str(out), "--no-figures"]) == 0
    assert not (out / resultdir.INCOMPLETE).exists()
    resultdir.check_complete(out)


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
    for name in runs.LOG_ARRAYS:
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
    stored = sum(getattr(r, name).nbytes for name in runs.LOG_ARRAYS if name != "t")
    stored += r.iteration_bound.nbytes
    assert stored == r.steps * STORED_BYTES_PER_ROW == r.steps * 193
    assert r.compute_us.dtype == np.float32 and r.cost.dtype == np.float32 and r.status.dtype == np.int8
    for name in runs.LOG_DERIVED:  # built on access: a new array each time, no view of the log
        a, b = getattr(r, name), getattr(r, name)
        assert a.dtype == np.float64 and not np.shares_memory(a, b) and not a.flags.writeable, name


def test_the_measured_and_true_values_are_rebuilt_in_double_from_the_float_errors():
    # X = X_d - X_error in double (SimResult, C++) and in RunLog (numpy): bit for bit the same, and
    # within float32's 2^-24 of the error of the double pose the loop used (cpp/tests/test_simulation.cpp
    # checks that bound against an independent recomputation).
    from veloce_rt.config import ControllerSpec, ScenarioSpec

    r = vr.simulate(vr.PD(), vr.paper_scenario(), duration=0.3)
    for name, (desired, error) in runs.LOG_DERIVED.items():
        d, e = getattr(r, desired), getattr(r, error)
        assert d.dtype == np.float64 and e.dtype == np.float32
        np.testing.assert_array_equal(getattr(r, name), d - e.astype(np.float64))
        assert np.max(np.abs(e)) > 1e-6, name  # a real error is stored
    lg = runs.run(ControllerSpec("pd"), scenario=ScenarioSpec("short", duration=0.2))
    for name in runs.LOG_DERIVED:
        assert name in lg and name not in lg.arrays
        np.testing.assert_array_equal(lg[name], lg[runs.LOG_DERIVED[name][0]] - lg[runs.LOG_DERIVED[name][1]].astype(np.float64))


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
    assert runs.RunLog.load(out / "logs" / "pd.npz").meta["steps"] == 600000
    assert peak_kib * 1024 < 200e6, peak_kib


def test_figure_logs_keep_every_extreme_and_the_legends_rms_of_the_whole_log():
    from veloce_rt import plots
    from veloce_rt.config import ControllerSpec, ScenarioSpec

    lg = runs.run(ControllerSpec("pd"), scenario=ScenarioSpec("paper", duration=13.0))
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

    lg = runs.run(ControllerSpec("pd"), scenario=ScenarioSpec("short", duration=0.3))
    old = {k: v for k, v in lg.arrays.items() if not k.endswith("_error")}
    old.update({k: lg[k] for k in runs.LOG_DERIVED})
    runs.RunLog("old", lg.meta, old).save(tmp_path / "old.npz")
    back = runs.RunLog.load(tmp_path / "old.npz")
    assert "X" in back.arrays and "X_error" not in back.arrays and "X_error" in back
    for measured, (desired, error) in runs.LOG_DERIVED.items():
        np.testing.assert_array_equal(back[measured], lg[measured])
        np.testing.assert_array_equal(back[error], back[desired] - back[measured])
        np.testing.assert_allclose(back[error], lg[error], rtol=1e-6, atol=1e-12)
    paths = plots.paper_figures([back], tmp_path)
    assert len(paths) == 7 and all(p.stat().st_size > 10000 for p in paths)


def test_logs_are_compressed_float32_where_the_resolution_allows(tmp_path):
    from veloce_rt.config import ControllerSpec, ScenarioSpec

    lg = runs.run(ControllerSpec("pd"), scenario=ScenarioSpec("short", duration=0.2))
    p = lg.save(tmp_path / "a.npz")
    with zipfile.ZipFile(p) as zf:
        assert all(i.compress_type == zipfile.ZIP_DEFLATED for i in zf.infolist())
    back = runs.RunLog.load(p)
    for k in runs.LOG_FLOAT32:
        assert back[k].dtype == np.float32, k
        np.testing.assert_allclose(back[k], lg[k], rtol=1e-6, atol=1e-6 * (np.abs(lg[k]).max() + 1e-30))
    for k in ("t", "X", "X_d", "X_true", "q", "q_d", "q_true", "iterations", "status"):
        assert back[k].dtype == np.asarray(lg[k]).dtype and back[k].dtype != np.float32, k
        np.testing.assert_array_equal(back[k], lg[k])
    with zipfile.ZipFile(p) as zf:  # the errors are stored, the measured values rebuilt on load
        assert {"X_error.npy", "q_true_error.npy", "X_d.npy"} <= set(zf.namelist())
        assert "X.npy" not in zf.namelist()
    raw = sum(np.asarray(lg[k]).nbytes for k in runs.LOG_ARRAYS)
    assert p.stat().st_size < 0.6 * raw


def test_cli_log_every(tmp_path):
    out = tmp_path / "o"
    assert cli.main(["simulate", *FAST, "--log-every", "5", "--out", str(out), "--no-figures"]) == 0
    lg = runs.RunLog.load(next((out / "logs").glob("*.npz")))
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
    assert _run(["bench", "--horizons", "1,,5", "--duration", "0.05", "--no-progress"]) == cli.EXIT_ERROR  # a bad value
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


# --- round two, item 9: memory and bounds --------------------------------------------------------

#: 600 000 rows: the 600 s run at --log-every 10 of the issue, on which `plot` peaked at 235 MB.
LONG_ROWS = 600_000


def _long_log(src: runs.RunLog, rows: int) -> runs.RunLog:
    """A log of ``rows`` rows with the stored dtypes of a real one (its meta kept), with noise in
    quantization steps, as the encoders give, so that it compresses about as a real run's does
    (40 MB for 600 000 rows); made in seconds, not simulated for a minute."""
    rng = np.random.default_rng(0)
    t = np.arange(rows) * float(src.meta["period"])
    smooth = np.round(np.sin(np.outer(t, [0.5, 0.7, 1.1, 1.3])), 4)  # a desired path on a 0.1 mm grid
    arrays = {}
    for k, a in src.arrays.items():
        if a.ndim == 2:
            steps = rng.integers(-3, 4, (rows // 10 + 1, a.shape[1])).repeat(10, axis=0)[:rows]  # a count held 1 ms
            arrays[k] = (smooth * 0.1 + 1e-5 * steps).astype(a.dtype)
        elif k == "t":
            arrays[k] = t
        else:
            arrays[k] = rng.integers(0, 3, rows).astype(a.dtype)
    return runs.RunLog(src.name, {**src.meta, "steps": rows, "simulated_steps": rows}, arrays)


def test_plot_of_a_600000_row_log_peaks_under_200_mb(complete_dir, tmp_path):
    out = _copy(complete_dir, tmp_path / "long")
    (log_path,) = (out / "logs").glob("*.npz")
    _long_log(runs.RunLog.load(log_path), LONG_ROWS).save(log_path)
    assert log_path.stat().st_size > 30e6  # about the log (116 MB of arrays): it must not be read whole
    # A fresh interpreter, its own VmHWM (ru_maxrss of a child forked from pytest would carry
    # pytest's own size across the exec: test_a_600000_row_log_peaks_under_200_mb).
    code = (
        "import re, sys\n"
        "from veloce_rt import cli\n"
        "rc = cli.main(['plot', sys.argv[1]])\n"
        "print(rc, re.search(r'VmHWM:\\s+(\\d+) kB', open('/proc/self/status').read()).group(1))\n"
    )
    res = subprocess.run([sys.executable, "-c", code, str(out)], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    rc, peak_kib = (int(v) for v in res.stdout.split()[-2:])
    assert rc == 0 and len(list(out.glob("fig*.png"))) == 7
    assert peak_kib * 1024 < 200e6, peak_kib  # 235 MB before: every log loaded whole, kept while drawing


def test_an_opened_log_reads_one_array_at_a_time_and_draws_as_a_loaded_one(complete_dir, tmp_path):
    from veloce_rt import plots

    (log_path,) = (complete_dir / "logs").glob("*.npz")
    loaded, opened = runs.RunLog.load(log_path), runs.RunLog.open(log_path)
    assert isinstance(opened.arrays, runs.LazyArrays) and set(opened.arrays) == set(loaded.arrays)
    assert "X" in opened and "X_error" in opened.arrays and "bogus" not in opened.arrays
    assert not opened.arrays._kept  # nothing read yet: membership needs no read
    for k in ("X_d", "q_d", "tau"):
        np.testing.assert_array_equal(opened[k], loaded[k])
    assert len(opened.arrays._kept) == runs.LazyArrays.KEEP  # the last two only
    window = plots.zoom_window([loaded])
    a, b = plots.figure_log(loaded, window), plots.figure_log(opened, window)
    assert a.meta["figure"] == b.meta["figure"]
    for k in a.arrays:
        np.testing.assert_array_equal(a.arrays[k], b.arrays[k])


def test_an_opened_log_checks_its_arrays_without_reading_them(complete_dir, tmp_path):
    out = _copy(complete_dir, tmp_path / "ragged")
    (log_path,) = (out / "logs").glob("*.npz")
    log = runs.RunLog.load(log_path)
    log.arrays["tau"] = log.arrays["tau"][:-3]
    log.save(log_path)
    with pytest.raises(ValueError, match="its arrays differ in length"):
        runs.RunLog.open(log_path)
    log_path.write_bytes(b"PK\x03\x04garbage")
    with pytest.raises(ValueError, match="not a veloce-rt run log, or a truncated one"):
        runs.RunLog.open(log_path)


def test_a_sweep_past_the_limit_needs_force_and_says_so_in_one_line(tmp_path, capsys):
    from veloce_rt import sweep

    out = tmp_path / "huge"
    argv = ["sweep", "--param", "plant.payload_mass=0:1:1000000", "--no-progress", "--out", str(out)]
    assert _run(argv) == cli.EXIT_ERROR
    line = _one_line_error(capsys)
    assert f"1000000 points (1000000 grid) exceed the limit of {sweep.MAX_POINTS}" in line and "--force" in line
    assert not out.exists()  # refused before anything is made
    samples = ["sweep", "--param", "plant.payload_mass=uniform(0,1)", "--samples", str(sweep.MAX_POINTS + 1), "--no-progress"]
    assert _run([*samples, "--out", str(out)]) == cli.EXIT_ERROR
    assert "Monte Carlo samples" in _one_line_error(capsys)
    doc = (Path(__file__).resolve().parents[2] / "docs" / "experiments.md").read_text()
    assert f"{sweep.MAX_POINTS:,}".replace(",", " ") in doc and "--force" in doc  # the documented limit


def _fake_sweep(monkeypatch):
    """run_task and build_all that cost nothing: what the sweep itself holds, without the runs."""
    from veloce_rt import sweep

    result = {"metrics": {"rmse_tra_mm": 1.0, "rmse_rot_deg": 1.0, "rmse_q_deg": 1.0, "max_abs_torque": 1.0},
              "metrics_true": {}, "error": "", "compute": {"median_us": 1.0, "p99_us": 1.0}, "mean_iterations": 0.0,
              "fault_steps": 0}  # fmt: skip
    monkeypatch.setattr(sweep, "run_task", lambda task: result)
    monkeypatch.setattr(sweep, "build_all", lambda specs: None)
    monkeypatch.setattr(sweep, "plot_results", lambda r, out: [])


#: The measurement of test_a_forced_sweep_streams_its_rows_and_its_memory_stays_flat, in a fresh
#: interpreter: within the whole suite, what earlier tests left behind (caches, threads) moved
#: tracemalloc's peak by megabytes and made the bound order-dependent.
_SWEEP_MEMORY_PROBE = """
import json, sys, tracemalloc
from pathlib import Path
from veloce_rt import resultdir, runs, sweep
from veloce_rt.config import ControllerSpec
result = {"metrics": {"rmse_tra_mm": 1.0, "rmse_rot_deg": 1.0, "rmse_q_deg": 1.0, "max_abs_torque": 1.0},
          "metrics_true": {}, "error": "", "compute": {"median_us": 1.0, "p99_us": 1.0}, "mean_iterations": 0.0,
          "fault_steps": 0}
sweep.run_task = lambda task: result
sweep.build_all = lambda specs: None
sweep.plot_results = lambda r, out: []
root = Path(sys.argv[1])
peaks = {}
for points in (100, 300, 3000):  # the first, unmeasured, pays the one-time costs (imports, caches)
    spec = sweep.SweepSpec([sweep.parse_axis(f"reference.kp=1:1000:{points}")], reference=ControllerSpec("pd"),
                           candidate=ControllerSpec("pd"))
    out = resultdir.prepare_out_dir(root / str(points))
    tracemalloc.start()
    chunks = sweep.iter_sweep(spec, None, progress=False, force=True, chunk_points=100)
    sweep.write_streamed(chunks, spec.to_dict(), points, out)
    peaks[points] = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
print(json.dumps(peaks))
"""


def test_a_forced_sweep_streams_its_rows_and_its_memory_stays_flat(tmp_path):
    done = subprocess.run([sys.executable, "-c", _SWEEP_MEMORY_PROBE, str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    peaks = json.loads(done.stdout.strip().splitlines()[-1])
    small, large = peaks["300"], peaks["3000"]
    for points in (300, 3000):
        doc = json.loads((tmp_path / str(points) / "sweep.json").read_text())
        assert [r["point"] for r in doc["rows"]] == list(range(points)) and len(doc["timing"]) == points
        assert doc["runs"] == points + points // 100  # the candidate, the same at every point, runs once a chunk
        assert len((tmp_path / str(points) / "sweep.csv").read_text().splitlines()) == points + 1
    # Ten times the points, the same chunks of 100 points in memory; what grows is the axis's
    # values and the rows kept for the figures, about 1.1 kB a point (measured: 1.05 MB at 300
    # points, 4.19 MB at 3 000), and those rows stop at the figures' 10 000 points.
    assert large < small + 3000 * 1500, (small, large)


def test_run_sweep_keeps_its_rows_and_refuses_a_sweep_past_the_limit_unless_forced(monkeypatch):
    from veloce_rt import sweep

    _fake_sweep(monkeypatch)
    spec = sweep.SweepSpec([sweep.parse_axis(f"plant.payload_mass=0:1:{sweep.MAX_POINTS + 1}")])
    with pytest.raises(ValueError, match="exceed the limit"):
        sweep.run_sweep(spec, progress=False)
    small = sweep.SweepSpec([sweep.parse_axis("plant.payload_mass=0:1:5"), sweep.parse_axis("candidate.lambda_=100,200")])
    assert small.size() == 10 and list(small.iter_points()) == small.points()
    result = sweep.run_sweep(small, progress=False)
    assert len(result["rows"]) == 10 and result["runs"] == 15  # the PD baseline once per payload


@pytest.mark.parametrize(
    "target, code, message",
    [
        ("dir", cli.EXIT_OUTPUT, "is a directory, not a file"),
        ("below_file", cli.EXIT_OUTPUT, "is a file, not a directory"),
        ("proc", cli.EXIT_OUTPUT, "cannot"),
        ("empty", cli.EXIT_ERROR, "--out: empty path"),
    ],
)
def test_tune_checks_its_out_path_before_tuning(target, code, message, tmp_path, capsys, monkeypatch):
    from veloce_rt import tuning

    def never(*a, **k):
        raise AssertionError("tune_all ran before --out was checked")

    monkeypatch.setattr(tuning, "tune_all", never)
    (tmp_path / "afile").write_text("x")
    out = {"dir": str(tmp_path), "below_file": str(tmp_path / "afile" / "t.toml"), "proc": "/proc/veloce-rt/t.toml", "empty": ""}[target]
    assert _run(["tune", "--kind", "pd", "--trials", "1", "--no-progress", "--out", out]) == code
    assert message in _one_line_error(capsys)
    assert (tmp_path / "afile").read_text() == "x"


def test_tune_starts_once_its_out_path_is_writable(tmp_path, capsys, monkeypatch):
    from veloce_rt import tuning

    def reached(*a, **k):
        raise KeyboardInterrupt  # far enough: the search would start here

    monkeypatch.setattr(tuning, "tune_all", reached)
    out = tmp_path / "new" / "t.toml"
    assert _run(["tune", "--kind", "pd", "--trials", "1", "--no-progress", "--out", str(out)]) == cli.EXIT_INTERRUPTED
    assert out.parent.is_dir() and not out.exists() and not list(out.parent.iterdir())  # the probe file is gone


def test_tune_start_from_passes_the_files_bests_and_fails_on_a_bad_file_before_the_search(tmp_path, capsys, monkeypatch):
    from veloce_rt import tuning

    seen = {}

    def record(kinds, *a, **k):
        seen.update(kinds=kinds, starts=k["starts"])
        raise KeyboardInterrupt  # the search would start here

    monkeypatch.setattr(tuning, "tune_all", record)
    out = str(tmp_path / "t.toml")
    assert _run(["tune", "--kind", "pd", "--kind", "exfast", "--no-progress", "--out", out, "--start-from", str(tuning.TUNED_TOML)]) == cli.EXIT_INTERRUPTED
    shipped = tuning.load_tuned()
    assert seen["kinds"] == ("pd", "exfast")
    assert seen["starts"] == {"pd": [shipped["pd"]["settings"]], "exfast": [shipped["exfast"]["settings"]]}
    monkeypatch.setattr(tuning, "tune_all", lambda *a, **k: pytest.fail("tune_all ran with an unreadable --start-from"))
    capsys.readouterr()  # the interrupted run's line
    assert _run(["tune", "--kind", "pd", "--no-progress", "--out", out, "--start-from", str(tmp_path / "missing.toml")]) == cli.EXIT_ERROR
    assert "missing.toml: cannot read" in _one_line_error(capsys)


# --- round two, item 10: exit codes as documented ------------------------------------------------


@pytest.mark.parametrize("command", ["simulate", "compare", "bench", "sweep", "reproduce", "timing"])
@pytest.mark.parametrize("where", ["file", "below_file", "proc"])
def test_every_out_that_cannot_be_written_exits_4_before_anything_runs(command, where, tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("keep me")
    out = {"file": str(f), "below_file": str(f / "sub"), "proc": "/proc/veloce-rt-out"}[where]
    argv = {
        "simulate": ["simulate", *FAST],
        "compare": ["compare", "pd", "--scenario", "short", "--duration", "0.05", "--no-progress"],
        "bench": ["bench", "--horizons", "1", "--duration", "0.05", "--no-progress"],
        "sweep": ["sweep", "--param", "plant.payload_mass=0,0.1", "--duration", "0.05", "--workers", "1", "--no-progress"],
        "reproduce": ["reproduce", "--quick", "--no-harness", "--no-progress"],
        "timing": ["timing", "--quick", "--horizons", "1"],
    }[command]
    assert _run([*argv, "--out", out]) == cli.EXIT_OUTPUT
    line = _one_line_error(capsys)
    assert "--out" in line and ("is a file, not a directory" in line or "cannot create" in line), line
    assert f.read_text() == "keep me"


def _exit_table() -> dict[int, str]:
    """docs/experiments.md's exit-code table: code -> meaning."""
    doc = (Path(__file__).resolve().parents[2] / "docs" / "experiments.md").read_text()
    section = doc.split("## Exit codes", 1)[1].split("\n## ", 1)[0]
    rows = [ln.split("|") for ln in section.splitlines() if ln.startswith("| ") and ln.split("|")[1].strip().isdigit()]
    return {int(r[1]): r[2].strip() for r in rows}


def _raise(exc):
    def f(*a, **k):
        raise exc

    return f


#: For each documented exit code, commands that must give it, each keyed by words of the meaning
#: the table gives that code: a code or a meaning changed in the doc alone fails the walk.
EXIT_CASES = {
    "done": [["simulate", *FAST]],
    "bad input": [
        ["simulate", *FAST, "--set", "horizon=0"],  # a setting
        ["simulate", *FAST, "--duration", "-1"],  # an option's value refused by the parser
        ["simulate", *FAST, "--scenario", "moon"],  # not one of the choices
        ["bench", "--horizons", "1,,5", "--duration", "0.05", "--no-progress"],  # a number list with an empty item
        ["tune", "--trials", "x"],
        ["sweep", "--param", "plant.payload_mass=0:1:1000000"],  # past the sweep's limit without --force
        ["plot", "/nonexistent/dir"],
    ],
    "a malformed command line": [["simulate", *FAST, "--bogus"], ["simulate", "--duration"], ["nope"], []],
    "stopped early": [["simulate", "--controller", "pd", "--scenario", "short", "--duration", "0.5", "--no-progress",
                       "--plant", "payload_mass=1000"]],  # fmt: skip
    "could not be written": [["simulate", *FAST, "--out", "{file}"], ["simulate", *FAST, "--out", "{file}/sub"],
                             ["simulate", *FAST, "--out", "/proc/veloce-rt-out"]],  # fmt: skip
    "faulted": [["simulate", *FAULTING], ["compare", "pd", "pd:max_joint_velocity=0.001", "--scenario", "short", "--duration",
                                           "0.2", "--no-progress"]],  # fmt: skip
    "internal error": [("simulate", _raise(RuntimeError("kaboom")))],
    "interrupted": [("simulate", _raise(KeyboardInterrupt()))],
}


def test_the_exit_code_table_of_the_docs_is_what_the_commands_return(tmp_path, capsys, monkeypatch):
    table = _exit_table()
    assert set(table) == {cli.EXIT_OK, cli.EXIT_ERROR, cli.EXIT_USAGE, cli.EXIT_RUN_STOPPED, cli.EXIT_OUTPUT, cli.EXIT_FAULTED,
                          cli.EXIT_INTERNAL, cli.EXIT_INTERRUPTED}  # fmt: skip
    f = tmp_path / "afile"
    f.write_text("x")
    walked = set()
    for words, cases in EXIT_CASES.items():
        (code,) = [c for c, meaning in table.items() if words in meaning]  # the words name one row
        walked.add(code)
        for case in cases:
            with monkeypatch.context() as m:
                if isinstance(case, tuple):  # (command, what its run raises)
                    m.setattr(comparison, "run_many", case[1])
                    case = ["simulate", *FAST]
                argv = [a.replace("{file}", str(f)) for a in case]
                got = _run(argv)
            err = capsys.readouterr().err
            assert got == code, (argv, got, err)
            lines = [ln for ln in err.splitlines() if ln.strip()]
            assert "Traceback" not in err and "usage:" not in err, err
            if code in (cli.EXIT_FAULTED, cli.EXIT_INTERRUPTED):
                assert len(lines) >= 1, (argv, err)  # the warning per faulted run, or the interruption
            if code in (cli.EXIT_ERROR, cli.EXIT_USAGE, cli.EXIT_OUTPUT, cli.EXIT_INTERNAL):
                assert len(lines) == 1, (argv, err)  # one line: no usage block above it
    assert walked == set(table)  # every documented code walked


def test_a_malformed_command_line_is_one_line_without_the_usage_block(capsys):
    for argv, message in ((["simulate", "--bogus"], "veloce-rt simulate: error: unrecognized arguments: --bogus"),
                          (["simulate", "--duration"], "veloce-rt simulate: error: argument --duration: expected one argument"),
                          (["nope"], "veloce-rt: error: argument COMMAND: invalid choice"),
                          ([], "veloce-rt: error: a command is required")):  # fmt: skip
        assert _run(argv) == cli.EXIT_USAGE
        line = _one_line_error(capsys)
        assert line.startswith(message) and "--help" in line, line


def test_a_value_refused_by_the_parser_is_bad_input_like_the_same_value_in_a_setting(capsys, tmp_path):
    assert _run(["simulate", *FAST, "--duration", "-1"]) == cli.EXIT_ERROR
    assert "argument --duration: expected a positive finite number, got '-1'" in _one_line_error(capsys)
    assert _run(["simulate", *FAST, "--set", "kp=-1"]) == cli.EXIT_ERROR
    assert "kp" in _one_line_error(capsys)
    missing = tmp_path / "not-created" / "t.toml"  # a bad --trials fails before the folder is made
    for argv in (["tune", "--trials", "x"], ["tune", "--trials", "0", "--out", str(missing)], ["harness", "--cycles", "x"],
                 ["timing", "--out", "x", "--horizons", "y"], ["simulate", "--scenario", "moon"]):  # fmt: skip
        assert _run(argv) == cli.EXIT_ERROR, argv
        _one_line_error(capsys)
    assert not missing.parent.exists()


# --- round two, leftovers ------------------------------------------------------------------------


def test_a_scenario_spec_with_the_paper_preset_and_waypoints_is_refused():
    from veloce_rt.config import ScenarioSpec

    w = [[0, 0, -580, 0], [0, 0, -625, 0]]
    with pytest.raises(ValueError, match="preset 'paper' and waypoints_mm_deg: give one or the other"):
        ScenarioSpec("paper", w)
    assert ScenarioSpec(waypoints_mm_deg=w).preset == "custom" and ScenarioSpec("custom", w).preset == "custom"
    assert ScenarioSpec().preset == "paper" and ScenarioSpec.from_dict(ScenarioSpec(waypoints_mm_deg=w).to_dict()).preset == "custom"


def test_a_faulted_tuning_trial_scores_as_a_tripped_one_and_is_never_selected():
    from veloce_rt import tuning
    from veloce_rt.config import ControllerSpec, PlantSpec, ScenarioSpec

    # The default plant has no following-error trip: the faulted run is not a tripped one too
    # (on the realistic robot the uncontrolled arms trip it as well).
    scenario, plant = ScenarioSpec("short", duration=0.2), PlantSpec()
    reference = tuning.case_metrics(ControllerSpec("pd"), scenario, plant)
    faulted = tuning.case_metrics(ControllerSpec("pd", {"max_joint_velocity": 0.001}), scenario, plant)
    assert faulted["faulted"] and not faulted["tripped"] and not reference["faulted"]
    assert tuning.score(faulted, reference) == tuning.TRIP_SCORE > tuning.score(reference, reference)
    trials = [tuning.Trial(0, {}, 0.01, 0.1, False, [], True), tuning.Trial(1, {}, 0.9, 0.1, False), tuning.Trial(2, {}, 0.5, 0.2, True)]
    assert tuning.select(trials, 0.5) == (1, True)  # not the faulted trial's lower score, nor the tripped one
    assert trials[0].to_dict()["faulted"] is True and trials[0].failed and not trials[1].failed
    with pytest.raises(ValueError, match="every trial tripped or faulted"):
        tuning.select([trials[0], trials[2]], 0.5)


def test_reproduce_reports_a_faulted_run_and_exits_5(tmp_path, capsys, monkeypatch):
    from veloce_rt import ablation, fair
    from veloce_rt.config import ControllerSpec

    monkeypatch.setattr(reproduce_module, "REPRODUCE_VARIANTS", reproduce_module.REPRODUCE_VARIANTS[:1])
    monkeypatch.setattr(reproduce_module, "REPRODUCE_CONTROLLERS",
                        (ControllerSpec("pd"), ControllerSpec("exfast", {"max_joint_velocity": 0.001})))  # fmt: skip
    monkeypatch.setattr(reproduce_module, "ScenarioSpec", lambda *a, **k: vr_scenario_short())
    monkeypatch.setattr(reproduce_module, "computation_time", lambda *a, **k: {"source": reproduce_module.TIMING_SOURCE, "note": ""})
    monkeypatch.setattr(fair, "reproduce_stage", lambda *a, **k: {"figures": [], "faults": 2})
    monkeypatch.setattr(ablation, "reproduce_stage", lambda *a, **k: {"files": [], "faults": 0})
    monkeypatch.setattr(reproduce_module.report, "write_report", lambda *a, **k: None)
    out = tmp_path / "r"
    assert _run(["reproduce", "--quick", "--no-harness", "--no-progress", "--out", str(out)]) == cli.EXIT_FAULTED
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(lines) == 2, lines
    assert lines[0].startswith("veloce-rt reproduce: warning: nominal_exfast faulted: controller fault at t = ")
    assert "the fair evaluation (2 runs) faulted" in lines[1]
    manifest = json.loads((out / "manifest.json").read_text())  # the outputs are written all the same
    assert [f["run"] for f in manifest["faults"]][0] == "nominal_exfast" and manifest["stopped_early"] == []


@pytest.mark.parametrize("field, value, reading", [("max_joint_velocity", 1e-300, "joint velocity max |qd|"),
                                                   ("max_joint_angle", 1e-300, "joint angle max |q|")])  # fmt: skip
@pytest.mark.parametrize("make", [vr.PD, vr.ExFastNmpcPd, vr.PDFeedforward])
def test_a_fault_on_a_plausibility_limit_names_the_limit_and_the_reading(make, field, value, reading):
    r = vr.simulate(make(**{field: value}), _short_trajectory(), duration=0.05)
    assert r.faulted
    assert f"the measured {reading} = " in r.fault_reason and f"exceeds the controller's {field} = 1e-300" in r.fault_reason, r.fault_reason


def test_the_fair_speed_tables_have_a_faults_column_beside_trips():
    from veloce_rt import fair

    c = {"true_rmse_tra_mm": {"mean": 0.1}, "above_floor_rmse_tra_mm": {"mean": 0.05}, "chatter_rms_nm": {"mean": 0.3}, "trips": 1,
         "faults": 2, "runs": 5}  # fmt: skip
    sp = {"move_time_s": 0.2, "peak_acceleration_g": 2.9, "summary": {"controllers": {"pd_tuned": c}, "improvement_pct": {}}}
    labels = {"pd_tuned": "PD", **{k: k for k in fair.CANDIDATES}}
    speed = fair._speed_lines({"labels": labels, "speed": [sp]})
    assert any("PD: RMSE_tra [mm] / chatter [N m] / trips / faults" in ln for ln in speed), speed
    assert any(ln.startswith("| 0.2 | 2.90 | 0.1 / 0.3 / 1 / 2 |") for ln in speed), speed
    fast = fair._fast_series_lines({"fast_series": {"labels": labels, "description": "40 N m", "torque_limit_nm": 40.0,
                                                    "protocol": {}, "speed": [sp], "speed_verdict": [], "settings": {}}})  # fmt: skip
    assert any(ln.endswith("| 0.1 / 0.05 / 0.3 / 1 / 2 |") for ln in fast) and any("trips / faults" in ln for ln in fast), fast
    table = {"monte_carlo": {"scenario": {"description": "x"}, "summary": {"controllers": {"a": c}}}, "speed": [sp],
             "contour": {"summary": {"controllers": {"a": c}}}}  # fmt: skip
    assert fair.fault_count(table) == 6
    # a faulted run is counted, and left out of the means like a tripped one
    ok = {"tripped": False, "faulted": False, **{k: 1.0 for k, _ in fair.TABLE_METRICS}}
    bad = {**ok, "faulted": True, **{k: 100.0 for k, _ in fair.TABLE_METRICS}}
    summary = fair.summarize({"pd_tuned": [ok, bad]})["controllers"]["pd_tuned"]
    assert summary["faults"] == 1 and summary["trips"] == 0 and summary["true_rmse_tra_mm"]["mean"] == 1.0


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
