"""Property-based fuzzing of the command lines and of ``harness.run`` (Hypothesis; issue 22).

Three front ends, each fed generated input, valid and invalid:

- ``veloce-rt`` (in-process, through ``veloce_rt.cli.main(argv)``; a few examples through the
  installed script in a subprocess): generated option lists of simulate, compare, bench, sweep,
  plot and demo, and generated TOML files given to ``--config`` (wrong types, out-of-range
  values, unknown keys, nesting, strings where numbers belong, invalid TOML). Every invocation
  exits with a code of docs/experiments.md's table (never 70, never a traceback), prints exactly
  one error line when it fails (warning lines with 3 and 5, whose outputs are written), never
  prints or writes a NaN when it exits 0, and never replaces an output path that is a device or
  a symlink.
- ``veloce_rt.harness.run`` with generated arguments: a valid report, or ValueError/TypeError.
- ``veloce-rt-harness`` with generated argv lists (always ``--priority 0`` and a run of at most
  0.2 s): exit 0 with a valid JSON report, or a documented code (docs/harness.md section 3)
  with one line on stderr; never a signal, never 70.

The ``ci`` profile (the default, conftest.py) is derandomized; the subprocess tests draw fewer
examples there (``_subprocess_examples``), HYPOTHESIS_PROFILE=nightly draws many more.
Devices are private nodes (``mknod`` of /dev/null's and /dev/full's numbers in a temporary
folder) when the user may make them, so a bug replaces a copy, never /dev/null.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import re
import shutil
import stat
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
import tomli_w
from hypothesis import given, settings
from hypothesis import strategies as st

from veloce_rt import cli, harness

pytestmark = [
    pytest.mark.filterwarnings("ignore::RuntimeWarning"),
    pytest.mark.filterwarnings("ignore::UserWarning"),
]

#: docs/experiments.md, "Exit codes" (70 is a bug and 130 an interrupt: neither may come out here).
CLI_CODES = {cli.EXIT_OK, cli.EXIT_ERROR, cli.EXIT_USAGE, cli.EXIT_RUN_STOPPED, cli.EXIT_OUTPUT, cli.EXIT_FAULTED}
#: docs/harness.md section 3: 0 done, 1 runtime error, 2 bad arguments, 3 real time refused, 4 halted.
HARNESS_CODES = {harness.EXIT_OK, harness.EXIT_RUNTIME_ERROR, harness.EXIT_BAD_ARGUMENTS,
                 harness.EXIT_REALTIME_REFUSED, harness.EXIT_HALTED}  # fmt: skip
NAN = re.compile(r"\bnan\b", re.IGNORECASE)


def _subprocess_examples(ci: int, nightly: int = 400):
    """max_examples of a test that starts a process per example: few under ci, more otherwise."""
    current = settings.get_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
    return settings(max_examples=ci if current.derandomize else nightly)


# --- paths given as outputs: fresh, a file, a private device, a symlink -------------------------


def _make_device(path: Path, minor: int) -> bool:
    """A character device of /dev/null's (minor 3) or /dev/full's (7) numbers at path."""
    try:
        os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(1, minor))
        return True
    except (OSError, AttributeError):
        return False


class Paths:
    """Output paths of one example, inside a fresh temporary folder, and a check afterwards
    that the special ones are what they were (a device still a device, a symlink a symlink)."""

    def __init__(self, root: Path):
        self.root = root
        self.file = root / "afile.txt"
        self.file.write_text("keep me")
        self.null = root / "null"
        self.has_null = _make_device(self.null, 3)
        self.link_target = root / "target.json"
        self.link = root / "link.json"
        self.link.symlink_to(self.link_target)
        self.missing = root / "no" / "such" / "dir"

    def resolve(self, token: str) -> str:
        """A pool token ('@out', '@file', ...) as a path of this example."""
        table = {
            "@out": str(self.root / "out"), "@file": str(self.file),
            "@null": str(self.null if self.has_null else self.root / "out-null"), "@link": str(self.link),
            "@missing": str(self.missing), "@root": str(self.root), "@sub": str(self.file / "sub"),
            "@json": str(self.root / "report.json"), "@csv": str(self.root / "dump.csv"),
            "@npy": str(self.root / "dump.npy"), "@txt": str(self.root / "dump.txt"),
        }  # fmt: skip
        return table.get(token, token)

    def check_intact(self) -> None:
        if self.has_null:
            assert stat.S_ISCHR(os.lstat(self.null).st_mode), "a device given as an output was replaced"
        assert self.link.is_symlink(), "a symlink given as an output was replaced"
        assert self.file.read_text() == "keep me" or self.file.is_file(), "a file was replaced by something else"


# --- veloce-rt in-process --------------------------------------------------------------------


@contextlib.contextmanager
def _chdir(path: Path):
    """contextlib.chdir of Python 3.11, for 3.9 and 3.10 too."""
    before = os.getcwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(before)


def run_cli(argv: list[str], cwd: Path) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of veloce-rt ARGV, run in this process with cwd as the current
    folder (a relative path drawn, a file named '@out', is written there, not in the checkout)."""
    out, err = io.StringIO(), io.StringIO()
    with _chdir(cwd), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli.main(argv)
        except SystemExit as e:  # argparse: --help (0) or a malformed command line (2)
            code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
    return code, out.getvalue(), err.getvalue()


def _error_lines(stderr: str, code: int) -> list[str]:
    """The error lines of a failed command: the non-blank lines of stderr, without argparse's
    usage block above its one error line (exit 2) and without warning lines."""
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    if code == cli.EXIT_USAGE and lines and lines[0].startswith("usage:"):
        lines = lines[-1:] if lines[-1].startswith("veloce-rt") else lines
    return [ln for ln in lines if ": warning: " not in ln]


def _no_nan_in_outputs(root: Path) -> None:
    def refuse(token: str):
        raise AssertionError(f"a NaN or infinity ({token}) written in a result")

    for f in root.rglob("*.json"):
        if f.is_file() and not f.is_symlink():
            json.loads(f.read_text(), parse_constant=refuse)
    for f in root.rglob("*.md"):
        if f.is_file():
            assert not NAN.search(f.read_text()), f"NaN in {f}"


def check_cli(argv: list[str], paths: Paths) -> int:
    code, out, err = run_cli(argv, paths.root)
    assert "Traceback" not in err, f"veloce-rt {argv}: {err}"
    assert code in CLI_CODES, f"veloce-rt {argv} exited {code}: {err}"
    if code == cli.EXIT_OK:
        assert not NAN.search(out), f"veloce-rt {argv} exited 0 with a NaN in its output:\n{out}"
        assert not _error_lines(err, code) or all("error" not in ln for ln in _error_lines(err, code)), err
        _no_nan_in_outputs(paths.root)
    elif code in (cli.EXIT_RUN_STOPPED, cli.EXIT_FAULTED):
        assert all(": warning: " in ln for ln in err.splitlines() if ln.strip()), err
    else:
        lines = _error_lines(err, code)
        assert len(lines) == 1, f"veloce-rt {argv} exited {code} with {len(lines)} error lines:\n{err}"
        assert "error" in lines[0], lines[0]
    paths.check_intact()
    return code


# Pools of option values: valid ones (cheap: the runs stay at --duration 0.03 s or below),
# out-of-range ones, wrong types, empty ones and malformed ones.
NUMBERS = ["0.03", "0.01", "0.02", "0", "-1", "nan", "inf", "-inf", "1e-9", "abc", "", "0x10", "1,2", "[1]", "'0.1'"]
CONTROLLERS = ["pd", "exfast", "pd_observer", "exfast:horizon=2", "pd:kp=[1.0]", "pd:kp=abc", "nosuch", "", "pd:kp=",
               "pd:max_joint_velocity=0.001", "pd:kp=1e308", "pd:kp=nan", "pd:[[[[", "exfast:horizon=0",
               "exfast:observer_damping=1e3", "pd:kp=1,kp=2", "pd:label='a b'", "PD", "pd:nosuch=1",
               "exfast:delta_max=[0.1,0.1,0.1,0.1]", "exfast:delta_max=[0.1]", "pd_ff", "pd:kp=" + "[" * 3000]  # fmt: skip
ASSIGN = {
    "--set": ["kp=100", "kd=20", "kp=-1", "kp='x'", "nosuch=1", "kp", "=1", "kp=[1]", "kp=inf", "max_joint_velocity=0.001",
              "horizon=2", "kd=1e308", "kp=", "kp=true"],
    "--model": ["plate_mass=0.3", "payload_mass=0.1", "plate_mass=-1", "plate_mass=1e308", "nosuch=1", "plate_mass=[1]", "plate_mass=x",
                "gravity=0"],
    "--plant": ["payload_mass=0.1", "one_period_delay=true", "encoder_counts_per_rev=0", "period=0", "payload_mass=-1",
                "velocity_filter_hz=1e308", "nosuch=2", "payload_mass='a'", "seed=-1", "substeps=0", "period=1e-9",
                "torque_limit=[1,2,3,4]", "payload_mass=[0.1]", "structural_mode_hz=80", "payload_mass=nan"],
    "--robot": ["plate_mass=0.3", "plate_mass=0.35", "plate_mass=0", "arm_length=-1", "nosuch=1", "screw_lead=1e308"],
    "--robot-error": ["actuator_inertia=0.1", "arm_inertia=-0.1", "actuator_inertia=-2", "actuator_inertia=nan", "nosuch=0.1",
                      "actuator_inertia=x"],
}  # fmt: skip
SCENARIO = {
    "--scenario": ["short", "paper", "contour", "pick_and_place", "bogus", ""],
    "--waypoints": ["0,0,-580,0; 0,0,-600,0", "0,0,-580,0; 10,0,-600,5; 0,0,-590,0", "", "1,2,3", "a,b,c,d", "0,0,-580,0;;", "1e308,0,-580,0; 0,0,-600,0",
                    "0,0,-580,0", "nan,0,-580,0; 0,0,-600,0"],
    "--move-time": ["0.1", "0.2", "0", "-1", "nan", "x", "1e-9"],
    "--dwell": ["0.1", "0.2", "0", "-1", "inf", "x"],
    "--duration": NUMBERS,
}  # fmt: skip
COMMON = {
    "--seed": ["0", "3", "7", "-1", "1.5", "x", "99999999999999999999999"],
    "--out": ["@out", "@link", "@out", "@file", "@null", "", "@sub", "@root"],
    "--workers": ["1", "1", "1", "0", "-1", "x"],
    "--log-every": ["1", "5", "2", "0", "-1", "x"],
    "--plant-seed": ["0", "4", "2", "-1", "x"],
}
FLAGS = ["--ideal-plant", "--ideal-sensors", "--realistic", "--no-figures", "--bogus", "-x", "positional", "--"]


@st.composite
def option_lists(draw, pools: dict[str, list[str]], flags: list[str]):
    """A list of options drawn from pools (name -> values, the first three valid) and flags (the
    valid ones first); now and then an option without its value (the last one)."""
    argv: list[str] = []
    for _ in range(draw(st.integers(0, 5))):
        if flags and draw(st.integers(0, 9)) == 0:
            argv.append(draw(st.sampled_from(flags)))
            continue
        name = draw(st.sampled_from(sorted(pools)))
        # Each pool starts with valid values (3 of them): drawn 3 times in 4, so that about half
        # of the lists are valid, and the runs behind them are exercised too.
        pool = pools[name]
        value = draw(st.sampled_from(pool if draw(st.integers(0, 3)) == 0 else pool[:3]))
        argv += [f"{name}={value}"] if draw(st.integers(0, 5)) == 0 else [name, value]
    if draw(st.integers(0, 19)) == 0:
        argv.append(draw(st.sampled_from(sorted(pools))))  # an option at the end, its value missing
    return argv


FAST = ["--no-progress", "--duration", "0.03"]


def _resolve(argv: list[str], paths: Paths) -> list[str]:
    """The pool tokens of argv as this example's paths, in both forms: '@out' and '--out=@out'."""
    out = []
    for a in argv:
        name, eq, value = a.partition("=")
        out.append(paths.resolve(a) if a.startswith("@") else f"{name}={paths.resolve(value)}" if eq and value.startswith("@") else a)
    return out


@pytest.mark.parametrize("command", ["simulate", "compare"])
@given(options=option_lists({"--controller": CONTROLLERS, **ASSIGN, **SCENARIO, **COMMON}, FLAGS))
def test_simulate_and_compare_exit_with_a_documented_code(command, options):
    with tempfile.TemporaryDirectory() as tmp:
        paths = Paths(Path(tmp))
        if command == "compare":  # compare's controllers are positional
            options = [a.removeprefix("--controller=") if a.startswith("--controller=") else a for a in options]
            options = [a for a in options if a != "--controller"]
        base = [command, *FAST, "--no-figures"] + (["--controller", "pd"] if command == "simulate" else ["pd"])
        check_cli(base + _resolve(options, paths), paths)


@given(options=option_lists({"--horizons": ["1", "1,2", "1,,5", "0", "x", "", "2,", "-1"], **ASSIGN, **SCENARIO,
                             **{k: v for k, v in COMMON.items() if k != "--log-every"}}, FLAGS))  # fmt: skip
def test_bench_exits_with_a_documented_code(options):
    with tempfile.TemporaryDirectory() as tmp:
        paths = Paths(Path(tmp))
        check_cli(["bench", *FAST, "--horizons", "1", *_resolve(options, paths)], paths)


SWEEP = {
    "--param": ["plant.payload_mass=0,0.1", "bogus", "plant.nosuch=1", "controller.kp=1,2", "reference.kp=100,200",
                "plant.payload_mass=uniform(0,0.1)", "plant.payload_mass=", "error.actuator_inertia=normal(0,0.1)",
                "plant.payload_mass=0:0.1:2", "plant.payload_mass=0:0.1:0", "plant.payload_mass=a,b",
                "plant.payload_mass=uniform(1,0)", "candidate.horizon=1,0", "scenario.move_time=0.1"],
    "--samples": ["0", "2", "-1", "x"],
    "--reference": ["pd", "bogus", "pd:kp=[1]"],
    "--candidate": ["exfast", "nosuch", "exfast:horizon=0"],
    **{k: SCENARIO[k] for k in ("--move-time", "--duration")},
    "--out": ["@out", "@file", "@null", "", "@sub"],
    "--seed": COMMON["--seed"],
}  # fmt: skip


@given(options=option_lists(SWEEP, ["--bogus", "--realistic"]))
def test_sweep_exits_with_a_documented_code(options):
    with tempfile.TemporaryDirectory() as tmp:
        paths = Paths(Path(tmp))
        base = ["sweep", *FAST, "--workers", "1", "--out", str(paths.root / "sweep"),
                "--param", "plant.payload_mass=0"]  # fmt: skip
        check_cli(base + _resolve(options, paths), paths)


@given(options=option_lists({"--duration": ["0.01", "0", "-1", "nan", "x", ""],
                             "--print-every": ["0.005", "0", "inf", "x"]}, ["--bogus"]))  # fmt: skip
def test_demo_exits_with_a_documented_code(options):
    with tempfile.TemporaryDirectory() as tmp:
        check_cli(["demo", "--duration", "0.01", *options], Paths(Path(tmp)))


@given(target=st.sampled_from(["@missing", "@file", "@root", "@null", "", "@link", "/etc", "/proc/self"]),
       extra=st.sampled_from([[], ["--bogus"], ["x"]]))  # fmt: skip
def test_plot_on_what_is_not_a_result_directory_is_one_line(target, extra):
    with tempfile.TemporaryDirectory() as tmp:
        paths = Paths(Path(tmp))
        assert check_cli(["plot", paths.resolve(target), *extra], paths) != cli.EXIT_OK


# --- generated TOML files -----------------------------------------------------------------------

WRONG = st.sampled_from(["x", "", "0.1", True, [1.0], [[1]], {"a": 1}, -1, 0, 1e308, math.nan, math.inf, 10**30])


def _value(valid, bad=()):
    """A value drawn from the valid ones, or now and then (1 in 6) from the wrong ones: this
    field's bad values and the wrong types, ranges and nestings of every field."""
    wrong = st.one_of(st.sampled_from(list(bad)), WRONG) if bad else WRONG
    return st.integers(0, 5).flatmap(lambda k: wrong if k == 0 else st.sampled_from(valid))


def _maybe_table(draw, fields: dict) -> dict:
    """A table of some of fields (name -> strategy) and, now and then, an unknown key."""
    table = {k: draw(s) for k, s in fields.items() if draw(st.integers(0, 2)) == 0}
    if draw(st.integers(0, 7)) == 0:
        table[draw(st.sampled_from(["nosuch", "Horizon", "kp ", "1", "payload-mass"]))] = draw(WRONG)
    return {k: v for k, v in table.items() if v is not None}


#: A controller table's fields by kind (a setting another kind does not have is its own error).
COMMON_CONTROLLER_FIELDS = {"label": _value(["a", "N_p 2"]), "kp": _value([100.0, 2500]),
                            "max_joint_velocity": _value([50.0], [0.001])}  # fmt: skip
CONTROLLER_FIELDS = {
    "pd": COMMON_CONTROLLER_FIELDS,
    "exfast": {**COMMON_CONTROLLER_FIELDS, "horizon": _value([1, 2], [0]), "delta_max": _value([[0.1, 0.1, 0.1, 0.1]], [[0.1]]),
               "observer_damping": _value([0.7], [1e3])},
}  # fmt: skip


@st.composite
def controller_tables(draw):
    kind = draw(st.sampled_from(["pd", "exfast", "pd", "exfast", "bogus", "PD", 5]))
    table = _maybe_table(draw, CONTROLLER_FIELDS.get(kind, CONTROLLER_FIELDS["exfast"]))
    return {"kind": kind, **table} if draw(st.integers(0, 9)) else table  # now and then no kind


PLANT_FIELDS = {
    "payload_mass": _value([0.0, 0.1]),
    "period": _value([1e-4], [0.0]),
    "velocity_filter_hz": _value([200.0], [1e308]),
    "encoder_counts_per_rev": _value([0, 4096]),
    "one_period_delay": _value([True, False]),
    "ideal": _value([True, False]),
    "realistic": _value([False]),
    "seed": _value([0, 3]),
}
SCENARIO_FIELDS = {
    "preset": _value(["short", "paper"], ["custom", "contour", "bogus"]),
    "waypoints_mm_deg": _value([[[0, 0, -580, 0], [0, 0, -600, 0]]], [[[0, 0, -580]], []]),
    "move_time": _value([0.1, 0.5]),
    "dwell": _value([0.1]),
    "duration": _value([0.03]),
}


@st.composite
def toml_texts(draw):
    """The text of a TOML experiment file: mostly a generated document (tomli_w), sometimes a
    malformed or deeply nested one."""
    kind = draw(st.integers(0, 9))
    if kind == 0:
        return draw(st.sampled_from([
            "seed = ", "[scenario\npreset = 'short'", "x = [" * 5000 + "]" * 5000, "[[controllers]]\n" * 3,
            "seed = 1\nseed = 2", "\x00\x01", "[plant]\npayload_mass = 0.1\n[plant]\n", "a.b.c.d.e.f = 1",
            "controller = " + "{a = " * 600 + "1" + "}" * 600,
        ]))  # fmt: skip
    doc: dict = {}
    if draw(st.booleans()):
        doc["seed"] = draw(_value([0, 1]))
    if draw(st.booleans()):
        doc["scenario"] = _maybe_table(draw, SCENARIO_FIELDS)
    if draw(st.booleans()):
        plant = _maybe_table(draw, PLANT_FIELDS)
        if draw(st.integers(0, 3)) == 0:
            plant["robot"] = draw(st.one_of(st.just({"plate_mass": 0.3}), st.just({"plate_mass": "x"}), WRONG))
        if draw(st.integers(0, 3)) == 0:
            plant["robot_error"] = draw(st.one_of(st.just({"actuator_inertia": 0.1}), WRONG))
        doc["plant"] = plant
    shape = draw(st.integers(0, 3))
    if shape == 1:
        doc["controller"] = draw(controller_tables())
    elif shape >= 2:
        doc["controllers"] = [draw(controller_tables()) for _ in range(draw(st.sampled_from([1, 1, 2, 3, 0])))]
        if shape == 3 and doc["controllers"]:
            doc["controllers"][0]["model"] = draw(st.one_of(st.just({"plate_mass": 0.3}), st.just({"plate_mass": [1.0]}), WRONG))
    if draw(st.integers(0, 4)) == 0:
        doc[draw(st.sampled_from(["nosuch", "sweep", "Seed"]))] = draw(st.one_of(WRONG, st.just({"samples": "x"})))
    try:
        return tomli_w.dumps(doc)
    except (TypeError, ValueError):  # a value TOML cannot hold (a list mixing tables and numbers)
        return tomli_w.dumps({"seed": 1})


@pytest.mark.parametrize("command", ["simulate", "compare"])
@given(text=toml_texts(), extra=st.sampled_from([[], ["--controller", "pd"], ["--duration", "x"]]))
def test_generated_toml_files_exit_with_a_documented_code(command, text, extra):
    with tempfile.TemporaryDirectory() as tmp:
        paths = Paths(Path(tmp))
        config = paths.root / "experiment.toml"
        config.write_text(text, encoding="utf-8")
        if command == "compare":
            extra = [a for a in extra if a != "--controller"]
        # --duration on the command line keeps every run short, whatever the file asks.
        check_cli([command, "--config", str(config), *FAST, "--no-figures", *extra], paths)


def test_the_toml_strategy_draws_valid_files_too():
    """Not only errors: a property over files that all fail would prove little."""
    codes = []

    @settings(max_examples=30, derandomize=True)
    @given(text=toml_texts())
    def collect(text):
        with tempfile.TemporaryDirectory() as tmp:
            paths = Paths(Path(tmp))
            (paths.root / "e.toml").write_text(text, encoding="utf-8")
            codes.append(check_cli(["simulate", "--config", str(paths.root / "e.toml"), *FAST, "--no-figures"], paths))

    collect()
    assert cli.EXIT_OK in codes and cli.EXIT_ERROR in codes, codes


# --- a few through the installed script, in a subprocess --------------------------------------


def _script() -> str:
    exe = Path(sys.executable).with_name("veloce-rt")
    return str(exe) if exe.exists() else shutil.which("veloce-rt") or "veloce-rt"


@_subprocess_examples(ci=6, nightly=60)
@given(options=option_lists({"--controller": CONTROLLERS, **ASSIGN, "--duration": NUMBERS}, ["--bogus"]))
def test_the_installed_script_exits_with_a_documented_code(options):
    with tempfile.TemporaryDirectory() as tmp:
        paths = Paths(Path(tmp))
        argv = ["simulate", *FAST, "--no-figures", "--controller", "pd", *_resolve(options, paths)]
        proc = subprocess.run([_script(), *argv], capture_output=True, text=True, timeout=120, cwd=tmp)
        assert proc.returncode in CLI_CODES, f"{argv}: exit {proc.returncode}: {proc.stderr}"
        assert "Traceback" not in proc.stderr, proc.stderr
        if proc.returncode == 0:
            assert not NAN.search(proc.stdout), proc.stdout
        elif proc.returncode not in (cli.EXIT_RUN_STOPPED, cli.EXIT_FAULTED):
            assert len(_error_lines(proc.stderr, proc.returncode)) == 1, proc.stderr
        paths.check_intact()


# --- veloce_rt.harness.run ----------------------------------------------------------------------

HARNESS_KWARGS = {
    "controller": st.sampled_from(["none", "pd", "exfast", "pd_observer", "pd_ff", "bogus", "", "pd:kp=[1]",
                                   "exfast:horizon=0", "pd:kp=x", 5, None, ["pd"]]),
    "duration_s": st.sampled_from([0.01, 0.005, 0, -1.0, math.nan, math.inf, 1e300, "0.01", True, None, 1e-9]),
    "cycles": st.sampled_from([None, 20, 0, -1, 1.5, "20", True, 10**12]),
    "period_us": st.sampled_from([100, 200, 9, 10**7, -1, 100.0, "100", True]),
    "priority": st.sampled_from([0, -1, 100, 0.0, "0", None]),
    "cpu": st.sampled_from([None, 0, -1, 1024, "0", 1.0]),
    "require_rt": st.sampled_from([False, True, 1, "no"]),
    "policy_overrun": st.sampled_from(["skip", "catchup", "bogus", "", 1]),
    "ignore_first": st.sampled_from([0, 5, -1, 10**9, 0.5]),
    "halt_after_misses": st.sampled_from([0, 1, -1, "x"]),
    "on_fault": st.sampled_from(["continue", "halt", "bogus", None]),
    "cpu_dma_latency_us": st.sampled_from([None, -1, 10**7, "0"]),
    "settings": st.sampled_from([None, {}, {"kp": 100.0}, {"kp": "x"}, {"nosuch": 1}, {"kp": [1.0]}, "horizon=5",
                                 {"kp": math.nan}, {"kp": None}, [("kp", 1)]]),
    "extra_args": st.sampled_from([(), ("--inject-nan-at-s", "0.005"), ("--bogus",), "--quiet", (1,), ("--payload", "-1"),
                                   ("--inject-overrun-at-cycle", "3", "--overrun-us", "300"), ("--seed", "x")]),
    "timeout": st.sampled_from([None, 30, 0, -1, math.nan, "5", True, 1e300]),
    "binary": st.sampled_from([None, "@missing", "@file", "@root", 5]),
    "json_path": st.sampled_from([None, "@json", "@null", "@link", "@root", "@missing"]),
    "dump": st.sampled_from([None, "@csv", "@npy", "@txt", "@json", "@null"]),
}  # fmt: skip


def _check_report(report) -> None:
    assert isinstance(report, dict) and {"tet_us", "latency_us", "cycles", "deadline"} <= set(report), report
    json.dumps(report, allow_nan=False)  # no NaN or infinity in the report


@_subprocess_examples(ci=40, nightly=600)
@given(data=st.data())
def test_harness_run_returns_a_report_or_raises_value_or_type_error(data):
    with tempfile.TemporaryDirectory() as tmp:
        paths = Paths(Path(tmp))
        kwargs = {"duration_s": 0.01, "priority": 0}
        for name in data.draw(st.lists(st.sampled_from(sorted(HARNESS_KWARGS)), max_size=4, unique=True)):
            value = data.draw(HARNESS_KWARGS[name], label=name)
            kwargs[name] = paths.resolve(value) if isinstance(value, str) and value.startswith("@") else value
        if kwargs.get("cycles") is not None and "duration_s" in kwargs and kwargs["duration_s"] == 0.01:
            del kwargs["duration_s"]  # the cycles drawn, not a conflict made by this test's default
        try:
            report = harness.run(**kwargs)
        except (ValueError, TypeError) as e:
            assert str(e).strip() and "\n" not in str(e).strip(), repr(e)
        else:
            _check_report(report)
        paths.check_intact()


# --- the binary's option parser -----------------------------------------------------------------

BINARY_OPTIONS = {
    "--controller": ["none", "pd", "exfast", "pd_ff", "pd_observer", "exfast_ff", "bogus", "", "exfast:horizon=0",
                     "pd:kp=[1]", "exfast:[[[", "pd:kp=nan", "exfast:horizon=2,delta_max=0.02", "pd:nosuch=1"],
    "--duration-s": ["0.01", "0.005", "0", "-1", "nan", "inf", "x", "", "1e-9", "1e300", "0x10"],
    "--cycles": ["50", "200", "0", "-1", "x", "1e3", "99999999999999999999", "100000000000"],
    "--period-us": ["100", "50", "1000", "9", "1000001", "-5", "x", "100.5"],
    "--priority": ["0", "-1", "100", "x", "0.5"],
    "--cpu": ["0", "-1", "1024", "x"],
    "--cpu-dma-latency": ["-1", "0", "1000001", "x"],
    "--policy-overrun": ["skip", "catchup", "x", ""],
    "--ignore-first": ["0", "5", "-1", "1000000", "x"],
    "--halt-after-misses": ["0", "1", "-1", "x"],
    "--on-fault": ["continue", "halt", "x"],
    "--json": ["@json", "", "@null", "@link", "@root", "@missing", "@csv"],
    "--dump": ["@csv", "@npy", "@txt", "", "@json", "@null"],
    "--inject-nan-at-s": ["0.005", "-1", "100", "x"],
    "--inject-spike-at-s": ["0.005", "-1", "x"],
    "--spike-value": ["0.5", "nan", "1e308", "x"],
    "--inject-overrun-at-cycle": ["3", "-1", "100000", "x"],
    "--overrun-us": ["300", "0", "1e7", "x"],
    "--inject-joint": ["0", "3", "4", "-1", "x"],
    "--seed": ["1", "-1", "x"],
    "--payload": ["0.1", "-1", "101", "nan", "x"],
    "--histogram-us": ["400", "0", "1000001", "x"],
    "--config": ["@file", "@missing", "@root", "@null", "@toml", "@badtoml"],
    "--algorithm": ["LD_SLSQP", "bogus"],
    "--horizon": ["1", "0", "x", "1000000"],
    "--time-budget-us": ["0", "10", "-1", "nan", "x"],
}  # fmt: skip
BINARY_FLAGS = ["--dry-run", "--help", "--bogus", "x", "--", "--quiet=1", "--require-rt", "-h", "--quiet"]


def _binary() -> str:
    return str(harness.find_binary())


def _option_value(argv: list[str], name: str) -> str | None:
    value = None
    for i, a in enumerate(argv):
        if a == name and i + 1 < len(argv):
            value = argv[i + 1]
        elif a.startswith(name + "="):
            value = a.split("=", 1)[1]
    return value


@_subprocess_examples(ci=40, nightly=800)
@given(options=option_lists(BINARY_OPTIONS, BINARY_FLAGS))
def test_harness_binary_exits_with_a_report_or_one_line(options):
    with tempfile.TemporaryDirectory() as tmp:
        paths = Paths(Path(tmp))
        (paths.root / "ok.toml").write_text("[controller]\nkind = 'pd'\nkp = 100.0\n")
        (paths.root / "bad.toml").write_text("[controller\nkind = 3\n")
        resolved = [{"@toml": str(paths.root / "ok.toml"), "@badtoml": str(paths.root / "bad.toml")}.get(a, a)
                    for a in _resolve(options, paths)]  # fmt: skip
        # The report's own path first: a generated --json later takes its place.
        argv = ["--priority", "0", "--duration-s", "0.01", "--json", str(paths.root / "base.json"), *resolved]
        if "--cycles" in " ".join(resolved):
            argv = argv[:2] + argv[4:]  # --cycles with the base duration would always be refused
        proc = subprocess.run([_binary(), *argv], capture_output=True, text=True, timeout=60, cwd=tmp)
        code = proc.returncode
        assert code >= 0, f"{argv}: killed by signal {-code}: {proc.stderr}"
        assert code in HARNESS_CODES, f"{argv}: exit {code}: {proc.stderr}"
        help_asked = any(a in ("--help", "-h") for a in argv)
        if code in (harness.EXIT_OK, harness.EXIT_HALTED) and not help_asked and "--dry-run" not in argv:
            path = _option_value(argv, "--json")
            if path and Path(path).is_file():
                text = Path(path).read_text()
                report = json.loads(text, parse_constant=lambda t: pytest.fail(f"{t} in the report {path}"))
                assert {"tet_us", "latency_us", "cycles", "deadline"} <= set(report), sorted(report)
        elif code == harness.EXIT_OK and "--dry-run" in argv and not help_asked:
            json.loads(proc.stdout, parse_constant=lambda t: pytest.fail(f"{t} in --dry-run's output"))
        elif code not in (harness.EXIT_OK, harness.EXIT_HALTED):
            lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
            assert len(lines) == 1, f"{argv}: exit {code} with {len(lines)} lines on stderr:\n{proc.stderr}"
        paths.check_intact()
