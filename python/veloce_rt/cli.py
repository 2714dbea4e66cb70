"""The ``veloce-rt`` command line: the one front end of every command, and the only module that
parses arguments (no library module imports it; ``python -m veloce_rt`` runs it).

Each subcommand is a pair of functions registered in ``SUBCOMMANDS``: one adds its arguments to
its parser (``_args_<name>``), the other runs it and returns an exit code (``cmd_<name>``). To
add a command, write the pair and append a ``Subcommand`` row. ``main`` turns every error into
one line and an exit code (EXIT_*).
"""

from __future__ import annotations

import argparse
import errno
import math
import subprocess
import sys
import time
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Callable, NamedTuple, NoReturn

from . import atomic, demo, harness, timing, tuning
from ._core import VeloceParams, __version__
from .atomic import OutputPathError, out_dir_path, write_json, write_text
from .bench import bench, bench_markdown
from .comparison import compare
from .config import (
    IDEAL_SENSORS,
    ControllerSpec,
    ExperimentConfig,
    PlantSpec,
    ScenarioSpec,
    load_toml,
    parse_assignments,
    parse_controller,
    parse_waypoints,
    plant_from_table,
    scenario_from_table,
    settings_class,
    validate_settings,
)
from .jsonable import plain
from .redraw import redraw
from .reproduce import reproduce
from .resultdir import prepare_out_dir, read_manifest, write_manifest, write_or_mark
from .sweep import MAX_POINTS as SWEEP_MAX_POINTS
from .sweep import SweepSpec, check_size, executor_for, iter_sweep, parse_axis, spec_from_config, write_streamed
from .tables import faulted_runs, fmt_pct

# --- exit codes, parsers and error handling ---------------------------------------------

#: Exit codes of ``veloce-rt`` (docs/experiments.md, "Exit codes").
EXIT_OK = 0
EXIT_ERROR = 1  #: bad input: any value (of an option, a setting, a file), a result directory
EXIT_USAGE = 2  #: the command line's shape: an unknown command or option, a missing value or argument
EXIT_RUN_STOPPED = 3  #: a closed-loop run stopped early (the plant failed); the outputs are written
EXIT_OUTPUT = 4  #: an output path that cannot be written: a file where a directory goes, below a file, /proc, read-only, full
EXIT_FAULTED = 5  #: a controller faulted during a closed-loop run (zero torque from then on); the outputs are written
EXIT_INTERNAL = 70  #: a bug: an unexpected exception (run again with --debug and report it)
EXIT_INTERRUPTED = 130  #: Ctrl-C; partial output removed or marked INCOMPLETE


class Parser(argparse.ArgumentParser):
    """argparse with the exit codes of ``veloce-rt`` (docs/experiments.md, "Exit codes"): a
    command line of the wrong shape (an unknown command or option, an option without its value,
    a missing argument) is EXIT_USAGE, and one line on stderr, not the usage block."""

    def error(self, message: str) -> NoReturn:
        self.exit(self._code(), f"{self.prog}: error: {' '.join(message.split())}; see {self.prog} --help\n")

    def _code(self) -> int:
        return EXIT_USAGE


class CommandParser(Parser):
    """A command's parser: a value the parser refuses (not a number, out of its range, not one
    of the choices) is bad input, EXIT_ERROR, as the same value refused anywhere else is (a
    setting, a TOML file); only the shape of the command line is EXIT_USAGE."""

    def _code(self) -> int:
        # argparse calls error() while it handles the ArgumentError of a value: its type
        # function raised (the ArgumentError's context), or the value is not among the choices.
        err = sys.exc_info()[1]
        if isinstance(err, argparse.ArgumentError) and (
            isinstance(err.__context__, (argparse.ArgumentTypeError, ValueError, TypeError)) or err.message.startswith("invalid choice")
        ):
            return EXIT_ERROR
        return EXIT_USAGE


def number_type(kind: type, minimum: float, *, many: bool = False, finite: bool = False) -> Callable[[str], Any]:
    """An argparse type: text -> a ``kind`` (int or float) >= minimum (finite: > minimum and
    finite); many: a comma-separated list of them, at least one. The one checker of every
    numeric option: its message names what was expected and what was given."""
    one, several = ("an integer", "integers") if kind is int else ("a number", "numbers")
    if finite:
        bound = "a positive finite number" if minimum == 0 else f"a finite number > {minimum:g}"
    else:
        bound = f"{one} >= {minimum:g}"
    plural = f"{several} >= {minimum:g} separated by commas"

    def parse(text: str) -> Any:
        try:
            # Every item of a list must be there: '1,,5' is a typo, not the list 1,5.
            if many and any(not v.strip() for v in text.split(",")):
                raise ValueError(text)
            values = [kind(v) for v in text.split(",")] if many else [kind(text)]
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {several + ' separated by commas (no empty item)' if many else one}, got {text!r}") from None
        ok = (lambda v: minimum < v < math.inf) if finite else (lambda v: v >= minimum)
        if not values or not all(ok(v) for v in values):
            raise argparse.ArgumentTypeError(f"expected {plural if many else bound}, got {text!r}")
        return values if many else values[0]

    parse.__name__ = f"{'list of ' if many else ''}{kind.__name__}"
    return parse


#: argparse types: a finite number > 0, an integer >= 1, an integer >= 0, '1,5,10' (each >= 1).
positive_float = number_type(float, 0.0, finite=True)
positive_int = number_type(int, 1)
non_negative_int = number_type(int, 0)
int_list = number_type(int, 1, many=True)


def _output_hint(e: OSError) -> str:
    hints = {
        errno.ENOSPC: "free some space or choose another --out",
        errno.EDQUOT: "free some space or choose another --out",
        errno.EROFS: "the file system is read-only: choose another --out",
        errno.EACCES: "no permission: choose another --out or fix the permissions",
        errno.EPERM: "no permission: choose another --out or fix the permissions",
        errno.ENOTDIR: "a path component is a file, not a directory: choose another --out",
        errno.EEXIST: "a file of that name exists: remove it or choose another --out",
        errno.EISDIR: "that path is a directory, not a file",
        errno.ENAMETOOLONG: "choose a shorter path",
    }
    return hints.get(e.errno or 0, "check the path and the disk")


def describe_error(e: BaseException) -> tuple[int, str]:
    """(exit code, one-line message) of an exception escaping a command."""
    if isinstance(e, OutputPathError):  # an output path checked before the work (atomic.ensure_out_dir)
        return EXIT_OUTPUT, str(e)
    if isinstance(e, OSError) and e.errno is None:  # raised with a message of ours, e.g. PermissionError("...")
        return EXIT_ERROR, str(e) or type(e).__name__
    if isinstance(e, FileNotFoundError):
        return EXIT_ERROR, f"{e.filename}: no such file or directory" if e.filename else str(e)
    if isinstance(e, (ValueError, TypeError, KeyError, zipfile.BadZipFile, EOFError)) and not isinstance(e, OSError):
        text = str(e) or type(e).__name__
        if isinstance(e, (zipfile.BadZipFile, EOFError)):
            text = f"a file is truncated or not what it should be ({type(e).__name__}: {text}); run the command again"
        return EXIT_ERROR, text
    if isinstance(e, OSError):
        where = f"{e.filename}: " if e.filename else ""
        reason = e.strerror or str(e)
        return EXIT_OUTPUT, f"{where}{reason}; {_output_hint(e)}"
    return EXIT_INTERNAL, f"internal error ({type(e).__name__}: {e}); run again with --debug for the traceback and report it"


def run_parsed(command: str, args: argparse.Namespace) -> int:
    """``args._run(args)``, the command's exit code; an error is one line on stderr and its
    code (describe_error), or its traceback with ``--debug``."""
    try:
        return int(args._run(args))
    except KeyboardInterrupt:
        if getattr(args, "debug", False):
            raise
        print(f"veloce-rt {command}: interrupted; partial output removed or marked INCOMPLETE", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as e:  # one line, not a traceback (unless --debug)
        if getattr(args, "debug", False):
            raise
        code, message = describe_error(e)
        print(f"veloce-rt {command}: error: {' '.join(message.split())}", file=sys.stderr)
        return code


def unrecognized(where: str, unknown: Sequence[str]) -> int:
    """Arguments no parser took: said by the command's name, as its other errors are."""
    print(f"{where}: error: unrecognized arguments: {' '.join(unknown)}; see {where} --help", file=sys.stderr)
    return EXIT_USAGE


DEBUG_HELP = "show the Python traceback of an error instead of one line"


# --- shared options of the experiment commands ----------------------------------------------


def _args_common(parser: argparse.ArgumentParser, out_default: str | None = None, config: bool = True) -> None:
    if config:
        parser.add_argument("--config", metavar="FILE", help="TOML file of settings (docs/experiments.md); options given here override it")
    parser.add_argument("--seed", type=non_negative_int, default=None, help="random seed (Monte Carlo sampling; recorded in the outputs) (default 0)")
    parser.add_argument(
        "--out", metavar="DIR", default=out_default,
        help=f"directory for logs, tables and figures (default {out_default})" if out_default else "directory for logs, tables and figures (default: print only)",
    )  # fmt: skip
    parser.add_argument("--workers", type=positive_int, default=None, help="parallel runs (default: the number of cores, at most 4)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")


def _args_scenario(parser: argparse.ArgumentParser, default: str) -> None:
    g = parser.add_argument_group("scenario")
    g.add_argument("--scenario", choices=("paper", "short", "pick_and_place", "contour"), default=None,
                   help=f"paper: docs/model.md's scenario (13 s); short: S0, W1, W3, W1 (3 s); pick_and_place: the "
                        f"cycles of vr.pick_and_place at --move-time; contour: vr.contour_scenario (default {default})")  # fmt: skip
    g.add_argument("--waypoints", metavar="'X,Y,Z,A; ...'", default=None,
                   help="custom waypoints: x, y, z [mm] and alpha [deg], rows separated by ';'")  # fmt: skip
    g.add_argument("--move-time", type=positive_float, default=None, help="duration of each motion [s] (default 0.5)")
    g.add_argument("--dwell", type=positive_float, default=None, help="rest after each motion [s] (default 0.5)")
    g.add_argument("--duration", type=positive_float, default=None, help="closed-loop run time [s] (default: the whole trajectory)")
    g.add_argument("--time-scaling", action="store_true", default=None,
                   help="the time-scaling governor between the trajectory and the controller: a motion that asks more "
                        "torque than the limit keeps its path and slows down (docs/time_scaling.md)")  # fmt: skip
    g.add_argument("--time-scaling-margin", type=float, default=None, metavar="SHARE",
                   help="share of the torque limit the governor keeps for the feedback, in [0, 1) (default 0.25; "
                        "implies --time-scaling)")  # fmt: skip


def _args_plant(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("plant (the simulated robot)")
    g.add_argument("--plant", action="append", metavar="NAME=VALUE", default=[],
                   help="a PlantOptions field, e.g. payload_mass=0.1, encoder_counts_per_rev=0, one_period_delay=true (repeatable)")  # fmt: skip
    g.add_argument("--robot", action="append", metavar="NAME=VALUE", default=[],
                   help="a VeloceParams field of the true robot (the controllers keep the nominal model) (repeatable)")  # fmt: skip
    g.add_argument("--robot-error", action="append", metavar="NAME=FRACTION", default=[],
                   help="relative error of a true-robot VeloceParams field, e.g. actuator_inertia=0.1 for +10 %% (repeatable)")  # fmt: skip
    g.add_argument("--ideal-plant", action="store_true", help="start from PlantOptions.ideal(): the controllers' model exactly")
    g.add_argument("--ideal-sensors", action="store_true", help="exact joint angles and velocities (no encoder, no filter)")
    g.add_argument("--realistic", action="store_true",
                   help="start from PlantOptions.realistic(seed): model error, actuator dynamics, Stribeck friction, "
                        "the arm's structural mode, the following-error trip (docs/model.md)")  # fmt: skip
    g.add_argument("--plant-seed", type=non_negative_int, default=None, help="seed of the realistic robot's draw (default 0)")


def _args_log_every(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--log-every", type=positive_int, default=1, metavar="N",
                        help="keep every N-th control period in the log (bounded memory for long runs; the metrics "
                             "still cover every period) (default 1: every period)")  # fmt: skip


def _progress(args: argparse.Namespace) -> bool:
    return not getattr(args, "no_progress", False)


def _time_scaling(args: argparse.Namespace, given: Any) -> Any:
    """[scenario] time_scaling with --time-scaling and --time-scaling-margin on top."""
    margin = getattr(args, "time_scaling_margin", None)
    if margin is not None:
        return {**(given if isinstance(given, dict) else {}), "margin": margin}
    return True if getattr(args, "time_scaling", None) and not given else given


def experiment_config(args: argparse.Namespace, default_scenario: str) -> ExperimentConfig:
    """The TOML file (if any) with the command-line options on top."""
    cfg = load_toml(args.config) if getattr(args, "config", None) else ExperimentConfig(scenario=ScenarioSpec(default_scenario))
    if getattr(args, "config", None) and "scenario" not in cfg.given:
        cfg.scenario = ScenarioSpec(default_scenario)
    sc = cfg.scenario
    if any(getattr(args, k, None) is not None for k in ("scenario", "waypoints", "move_time", "dwell", "duration", "time_scaling",
                                                        "time_scaling_margin")):  # fmt: skip
        if args.waypoints is not None and args.scenario is not None:
            raise ValueError(f"--scenario {args.scenario} and --waypoints: give one or the other")
        if args.waypoints is not None:  # '' too: an empty list of waypoints is an error, not the paper's
            preset, waypoints = "custom", parse_waypoints(args.waypoints, "--waypoints")
        elif args.scenario:
            preset, waypoints = args.scenario, None
        else:
            preset, waypoints = sc.preset, (sc.waypoints_mm_deg if sc.preset == "custom" else None)
        cfg.scenario = scenario_from_table({
            "preset": preset,
            "waypoints_mm_deg": waypoints,
            "move_time": args.move_time if args.move_time is not None else sc.move_time,
            "dwell": args.dwell if args.dwell is not None else sc.dwell,
            "duration": args.duration if args.duration is not None else sc.duration,
            "time_scaling": _time_scaling(args, sc.time_scaling),
        })  # fmt: skip
    if hasattr(args, "plant"):
        # Names and types checked here, once, as the TOML file's were; values when the run
        # builds the plant (before anything runs or is written).
        p = cfg.plant
        table = {**parse_assignments(args.plant, "--plant"), "robot": parse_assignments(args.robot, "--robot"),
                 "robot_error": parse_assignments(args.robot_error, "--robot-error")}  # fmt: skip
        # Checked once, here, by the C++ reader (nothing given: nothing to check).
        # "Given" is an option on the command line, not a truthy value: period=0 or
        # encoder_counts_per_rev=0 are values to check (and refuse or use), not absences.
        given = plant_from_table(table) if (args.plant or args.robot or args.robot_error) else PlantSpec()
        cfg.plant = PlantSpec(
            p.ideal or args.ideal_plant,
            {**p.options, **(dict(IDEAL_SENSORS) if args.ideal_sensors else {}), **given.options},
            {**p.robot, **given.robot},
            {**p.robot_error, **given.robot_error},
            p.label,
            p.realistic or args.realistic,
            args.plant_seed if args.plant_seed is not None else (given.seed or p.seed),
        )
    if args.seed is not None:
        cfg.seed = args.seed
    return cfg


# --- reproduce ------------------------------------------------------------------------------


def _args_reproduce(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", metavar="DIR", default="results", help="output directory (default results)")
    parser.add_argument("--quick", action="store_true",
                        help="the short scenario (3 s) and the shortest timing and harness runs: a smoke test in well under a minute")  # fmt: skip
    parser.add_argument("--no-harness", action="store_true", help="skip the real-time harness run")
    parser.add_argument("--timing-horizons", type=int_list, default=None,
                        help="N_p of the computation-time comparison (default 1,5,10; with --quick 1,5)")  # fmt: skip
    parser.add_argument("--seed", type=non_negative_int, default=0, help="recorded in the manifest (every run is deterministic) (default 0)")
    parser.add_argument("--workers", type=positive_int, default=None, help="parallel closed-loop runs (default: cores, at most 4)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")


def cmd_reproduce(args: argparse.Namespace) -> int:
    start = time.perf_counter()
    manifest = reproduce(args.out, quick=args.quick, progress=_progress(args), harness=not args.no_harness, workers=args.workers,
                         seed=args.seed, timing_horizons=args.timing_horizons)  # fmt: skip
    table = (Path(args.out) / "table3.md").read_text().split("\n## ")[0]
    print(table)
    print(f"reproduce: wrote {args.out}/: table3.json, table3.md, timing.json, timing.md, harness.json, manifest.json, "
          f"report.html, {len(manifest['figures'])} figures and {len(manifest['runs'])} logs in {time.perf_counter() - start:.1f} s")  # fmt: skip
    # As simulate and compare: the outputs are written; a stopped or faulted run is not a success.
    for what, verb in (("stopped_early", "stopped early"), ("faults", "faulted")):
        for r in manifest.get(what, []):
            print(f"veloce-rt reproduce: warning: {r['run']} {verb}: {' '.join(r['reason'].split())}", file=sys.stderr)
    if manifest.get("stopped_early"):
        return EXIT_RUN_STOPPED
    return EXIT_FAULTED if manifest.get("faults") else EXIT_OK


# --- simulate -------------------------------------------------------------------------------


def _args_simulate(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("controller")
    g.add_argument("--controller", metavar="KIND[:NAME=VALUE,...]", default=None,
                   help="pd, exfast, pd_observer (the ablation: no NMPC term), nlopt, classical; settings inline, "
                        "e.g. exfast:horizon=5,lambda_=100 (default exfast)")  # fmt: skip
    g.add_argument("--set", action="append", metavar="NAME=VALUE", default=[], help="a controller setting (repeatable), e.g. --set horizon=5")
    g.add_argument("--model", action="append", metavar="NAME=VALUE", default=[], help="a VeloceParams field of the controller's model (repeatable)")
    _args_scenario(parser, "paper")
    _args_plant(parser)
    _args_common(parser)
    parser.add_argument("--no-figures", action="store_true", help="with --out: write the log and tables only")
    _args_log_every(parser)


def cmd_simulate(args: argparse.Namespace) -> int:
    cfg = experiment_config(args, "paper")
    if not args.controller and len(cfg.controllers) > 1:
        # simulate runs one controller: running the first of several would drop the others.
        raise ValueError(f"config {args.config}: {len(cfg.controllers)} [[controllers]] tables, simulate runs one; "
                         "use veloce-rt compare, or choose one with --controller")  # fmt: skip
    base = parse_controller(args.controller) if args.controller else (cfg.controllers[0] if cfg.controllers else ControllerSpec("exfast"))
    settings = validate_settings(settings_class(base.kind), parse_assignments(args.set, "--set"), f"controller {base.kind} setting")
    model = validate_settings(VeloceParams, parse_assignments(args.model, "--model"), "model parameter")
    spec = ControllerSpec(base.kind, {**base.settings, **settings}, {**base.model, **model}, base.label)
    result = compare([spec], cfg.plant, cfg.scenario, args.out, command="simulate", seed=cfg.seed,
                     progress=_progress(args), workers=1, figures=not args.no_figures, log_every=args.log_every,
                     keep_arrays=False)  # fmt: skip
    return run_outcome("simulate", result["logs"])


def run_outcome(command: str, logs: Sequence[Any]) -> int:
    """The exit code of simulate and compare once their outputs are written: EXIT_RUN_STOPPED
    when a run stopped early, else EXIT_FAULTED when a controller faulted (its run went on with
    zero torque: the figures are of an uncontrolled robot), with one warning line on stderr per
    faulted run; else EXIT_OK."""
    for lg in faulted_runs(logs):
        reason = " ".join(str(lg.meta.get("fault_reason") or "status fault").split())
        print(f"veloce-rt {command}: warning: the controller of {lg.label} faulted: {reason}", file=sys.stderr)
    if any(lg.meta["error"] for lg in logs):
        return EXIT_RUN_STOPPED
    return EXIT_FAULTED if faulted_runs(logs) else EXIT_OK


# --- compare --------------------------------------------------------------------------------


def _args_compare(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("controllers", nargs="*", metavar="KIND[:NAME=VALUE,...]",
                        help="controllers side by side, the first the reference of the improvements "
                             "(default: pd exfast pd_observer), e.g. pd exfast exfast:horizon=5,label='N_p 5'")  # fmt: skip
    _args_scenario(parser, "paper")
    _args_plant(parser)
    _args_common(parser)
    parser.add_argument("--no-figures", action="store_true", help="with --out: write the logs and tables only")
    _args_log_every(parser)


def cmd_compare(args: argparse.Namespace) -> int:
    cfg = experiment_config(args, "paper")
    if args.controllers:
        specs = [parse_controller(c) for c in args.controllers]
    elif cfg.controllers:
        specs = cfg.controllers
    else:
        specs = [ControllerSpec("pd"), ControllerSpec("exfast"), ControllerSpec("pd_observer")]
    result = compare(specs, cfg.plant, cfg.scenario, args.out, command="compare", seed=cfg.seed,
                     progress=_progress(args), workers=args.workers, figures=not args.no_figures,
                     log_every=args.log_every, keep_arrays=False)  # fmt: skip
    return run_outcome("compare", result["logs"])


# --- bench ----------------------------------------------------------------------------------


def _args_bench(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--horizons", type=int_list, default=[1, 5, 10, 20], help="N_p values of Ex-Fast NMPC-PD (default 1,5,10,20)")
    parser.add_argument("--set", action="append", metavar="NAME=VALUE", default=[], help="an Ex-Fast NMPC-PD setting (repeatable)")
    _args_scenario(parser, "short, 2 s")
    _args_plant(parser)
    _args_common(parser)


def cmd_bench(args: argparse.Namespace) -> int:
    if not any(getattr(args, k) is not None for k in ("scenario", "waypoints", "duration")):
        args.scenario, args.duration = "short", 2.0
    cfg = experiment_config(args, "short")
    # '' is refused, not taken for "no --out"; a path that cannot be written fails before the runs
    out = prepare_out_dir(args.out) if args.out is not None else None

    def run() -> dict[str, Any]:
        return bench(args.horizons, cfg.scenario, cfg.plant, parse_assignments(args.set, "--set"), progress=_progress(args),
                     workers=args.workers or 1)  # fmt: skip

    b = run() if out is None else write_or_mark(out, run)
    md = bench_markdown(b)
    print(f"bench: per-step computation time on the {cfg.scenario.describe()}; plant: {cfg.plant.describe()}\n")
    print(md)
    print(f"Note: {b['note']}")
    if out is not None:

        def write() -> None:
            write_json(out / "bench.json", plain(b))
            write_text(out / "bench.md", f"# veloce-rt bench\n\n{md}\n{b['note']}\n")
            write_manifest(out, {"command": "bench", "files": ["bench.json", "bench.md"]})

        write_or_mark(out, write)
        print(f"bench: wrote {out}/bench.json and bench.md")
    return 0


# --- plot -----------------------------------------------------------------------------------


def _args_plot(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("dir", metavar="DIR", help="a directory written by reproduce, compare, simulate or sweep")


def cmd_plot(args: argparse.Namespace) -> int:
    redraw(args.dir)  # the text as given: redraw refuses an empty one (Path("") would be ".")
    return 0


# --- sweep ----------------------------------------------------------------------------------


def _args_sweep(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--param", action="append", metavar="NAME=VALUES", default=[],
                        help="a swept parameter (repeatable): plant.X, robot.X, error.X, controller.X, candidate.X, "
                             "reference.X or scenario.X; grid 'a,b,c' or 'start:stop:count', Monte Carlo 'uniform(lo,hi)', "
                             "'loguniform(lo,hi)', 'normal(mean,sd)', 'choice(a,b)'")  # fmt: skip
    parser.add_argument("--samples", type=non_negative_int, default=None, help="Monte Carlo samples (default 0: the full grid)")
    parser.add_argument("--reference", metavar="KIND[:NAME=VALUE,...]", default=None, help="the baseline (default pd)")
    parser.add_argument("--candidate", metavar="KIND[:NAME=VALUE,...]", default=None, help="the compared controller (default exfast)")
    parser.add_argument("--scheduler", metavar="ADDRESS", default=None,
                        help="run on a Dask distributed cluster (e.g. tcp://10.0.0.1:8786) instead of a local process pool")  # fmt: skip
    parser.add_argument("--force", action="store_true",
                        help=f"run a sweep of more than {SWEEP_MAX_POINTS} points (grid or samples); its rows are written as "
                             "they come, memory stays flat")  # fmt: skip
    _args_scenario(parser, "short")
    _args_plant(parser)
    _args_common(parser, out_default="sweep-results")


def cmd_sweep(args: argparse.Namespace) -> int:
    out_dir_path(args.out)  # an empty --out fails before anything else, not after the runs
    cfg = experiment_config(args, "short")
    from_file = spec_from_config(cfg.sweep) if cfg.sweep else {"axes": []}
    axes = {a.name: a for a in from_file["axes"]}
    for text in args.param:
        a = parse_axis(text)
        axes[a.name] = a
    ref = parse_controller(args.reference) if args.reference else from_file.get("reference", ControllerSpec("pd"))
    cand = parse_controller(args.candidate) if args.candidate else from_file.get("candidate", ControllerSpec("exfast"))
    samples = args.samples if args.samples is not None else from_file.get("samples", 0)
    spec = SweepSpec(list(axes.values()), samples, cfg.seed, ref, cand, cfg.plant, cfg.scenario)
    n = check_size(spec, args.force)  # past sweep.MAX_POINTS only with --force
    where = f"the Dask cluster at {args.scheduler}" if args.scheduler else f"{args.workers or 'all'} local worker process(es)"
    with executor_for(args.scheduler, args.workers) as executor:
        chunks = iter_sweep(spec, executor, progress=_progress(args), force=args.force)  # the first chunk checked: before anything runs
        out = prepare_out_dir(args.out)  # an --out that cannot be written fails here, before the runs
        print(f"sweep: {n} point(s) x 2 controllers on {where}; {cfg.scenario.describe()}")
        start = time.perf_counter()
        shown: list[int] = []

        def show(rows: list[dict[str, Any]]) -> None:  # the first 20 rows, as they come
            for r in rows[: max(0, 20 - len(shown))]:
                values = ", ".join(f"{a.name}={r[a.name]}" for a in spec.axes)
                print(f"  {values}: RMSE_tra {r['ref_rmse_tra_mm']:.4f} -> {r['cand_rmse_tra_mm']:.4f} mm "
                      f"({fmt_pct(r['improvement_tra_pct'])}), RMSE_q improvement {fmt_pct(r['improvement_q_pct'])}")  # fmt: skip
                shown.append(r["point"])

        paths = write_streamed(chunks, spec.to_dict(), n, out, on_rows=show)
    if n > 20:
        print(f"  ... {n - 20} more rows in {args.out}/sweep.csv")
    runs = read_manifest(out).get("sweep_runs")
    print(f"sweep: {runs} runs in {time.perf_counter() - start:.1f} s; wrote {', '.join(p.name for p in paths)} in {args.out}")
    return 0


# --- registry -------------------------------------------------------------------------



# --- veloce-rt demo --------------------------------------------------------------------------

DEMO_HELP = "print the model at home and run a brief plant simulation"


def _args_demo(parser: argparse.ArgumentParser) -> None:
    """The options of ``veloce-rt demo``."""
    parser.add_argument(
        "--duration", type=positive_float, default=0.1, help="simulated time of the plant run [s] (default 0.1)"
    )
    parser.add_argument(
        "--print-every", type=positive_float, default=0.02, help="interval between printed lines [s] (default 0.02)"
    )


def cmd_demo(args: argparse.Namespace) -> int:
    """``veloce-rt demo``: :func:`run` with the parsed options."""
    return demo.run(duration=args.duration, print_every=args.print_every)


# --- veloce-rt timing ------------------------------------------------------------------------

TIMING_HELP = "Fig. 4: per-step computation time of Ex-Fast NMPC-PD against NLopt (docs/nlopt.md)"


def _args_timing(parser: argparse.ArgumentParser) -> None:
    """The options of ``veloce-rt timing``."""
    p = parser
    p.add_argument("--out", required=True, help="output directory (timing.json, timing.md, fig4_timing.png)")
    p.add_argument("--horizons", type=int, nargs="+", default=list(timing.DEFAULT_HORIZONS))
    p.add_argument("--algorithms", nargs="+", default=list(timing.DEFAULT_ALGORITHMS))
    p.add_argument("--duration-fast", type=float, default=None, help="Ex-Fast run [s] (default 13; quick 0.5)")
    p.add_argument("--duration-slow", type=float, default=None, help="NLopt runs [s] (default 0.1; quick 0.005)")
    p.add_argument("--cost-samples", type=int, default=None, help="sampled steps for the cost gap (default 10)")
    p.add_argument("--run-budget", type=float, default=None, help="wall-time cap of one NLopt run [s] (default 60)")
    p.add_argument("--min-slow-steps", type=int, default=None, help="steps of a budget-limited run, at least (20)")
    p.add_argument("--probe-steps", type=int, default=None, help="steps of the budget probe (default 5)")
    p.add_argument("--quick", action="store_true", help="short runs (a smoke test, not a measurement)")
    p.add_argument("--no-parameterized", action="store_true", help="skip the NLopt-parameterized family")
    p.add_argument("--no-classical", action="store_true", help="skip the classical family")
    p.add_argument("--no-loop-states", action="store_true", help="skip the replay of the loop's own states")
    p.add_argument("--loop-state-duration", type=float, default=None,
                   help="recorded closed loop per scenario and N_p [s] (default 2; quick 0.05)")
    p.add_argument("--loop-state-replays", type=int, default=None, help="replays of each recording (default 3; quick 1)")


def cmd_timing(args: argparse.Namespace) -> int:
    """``veloce-rt timing``: :func:`veloce_rt.timing.compare` with the parsed options; prints its tables."""
    command = "veloce-rt " + " ".join(sys.argv[1:]) if sys.argv[1:2] == ["timing"] else None
    data = timing.compare(args.out, args.horizons, args.algorithms, args.duration_fast, args.duration_slow, args.quick,
                   args.cost_samples, run_budget_s=args.run_budget, min_slow_steps=args.min_slow_steps,
                   probe_steps=args.probe_steps, parameterized=not args.no_parameterized,
                   classical=not args.no_classical, command=command, loop_states=not args.no_loop_states,
                   loop_state_duration=args.loop_state_duration,
                   loop_state_replays=args.loop_state_replays)  # fmt: skip
    print(timing.markdown(data))
    return 0


# --- veloce-rt harness ------------------------------------------------------------------

HARNESS_HELP = "run a controller in the real-time loop of veloce-rt-harness and report its timing"


def _args_harness(parser: argparse.ArgumentParser) -> None:
    """The options of ``veloce-rt harness``; anything after ``--`` goes to the binary."""
    parser.add_argument("--controller", default="exfast", metavar="KIND[:NAME=VALUE,...]",
                        help="default exfast; none: baseline; e.g. exfast:horizon=5,delta_max=0.02, pd_observer "
                             "(checked by the binary: veloce-rt-harness --help)")  # fmt: skip
    parser.add_argument("--config", default=None, metavar="FILE.toml",
                        help="settings from a TOML file: [controller] and [plant] of an experiment file, or "
                             "[KIND.settings] of a tuned file (e.g. the package's tuned.toml)")  # fmt: skip
    parser.add_argument("--duration-s", type=float, default=None, help="run time [s] (default 1)")
    parser.add_argument("--cycles", type=int, default=None, help="run this many periods instead of --duration-s (not both)")
    parser.add_argument("--period-us", type=int, default=100, help="control period [us] (default 100)")
    parser.add_argument("--priority", type=int, default=80, help="SCHED_FIFO priority (default 80); 0: SCHED_OTHER")
    parser.add_argument("--cpu", type=int, default=None, help="pin the loop to this CPU")
    parser.add_argument("--require-rt", action="store_true", help="a refused SCHED_FIFO or mlockall is an error")
    parser.add_argument("--time-scaling", action="store_true",
                        help="the time-scaling governor: a reference asking more torque than the controller's "
                             "torque_limit slows down instead of tripping (a config's [time_scaling] sets it)")  # fmt: skip
    parser.add_argument("--json", dest="json_path", default=None, help="write the JSON report here")
    parser.add_argument("--dump", default=None, help="write every cycle here (.csv or .npy)")
    parser.add_argument("--sweep", default=None, metavar="SETTING=V1,V2,...",
                        help="run each value in the loop after an empty-loop baseline, e.g. horizon=1,5,10,20; "
                             "writes sweep_<setting>.md/.json to --out")  # fmt: skip
    parser.add_argument("--out", default=".", help="directory of the sweep table (default .)")
    parser.add_argument("extra", nargs="*", help="after --: more options of veloce-rt-harness (see its --help)")


def cmd_harness(args: argparse.Namespace) -> int:
    """Runs the binary with its summary on stdout; returns its exit code."""
    # The binary refuses the two together; said here with the options' names (and before a
    # sweep, which takes a duration only).
    if args.cycles is not None and (args.duration_s is not None or getattr(args, "sweep", None)):
        other = "--sweep (a sweep runs --duration-s per value)" if getattr(args, "sweep", None) else "--duration-s"
        raise ValueError(f"give --cycles or {other}, not both")
    if getattr(args, "sweep", None) and getattr(args, "time_scaling", False):
        raise ValueError("give --sweep or --time-scaling, not both (a sweep runs each value without the governor)")
    if getattr(args, "sweep", None):
        result = harness.sweep(
            args.sweep, controller=args.controller,
            duration_s=harness.DEFAULT_DURATION_S if args.duration_s is None else args.duration_s, period_us=args.period_us,
            priority=args.priority, cpu=args.cpu, require_rt=args.require_rt, out=args.out, config=args.config,
        )  # fmt: skip
        print(harness.sweep_markdown(result))
        return EXIT_OK  # a measurement: the table says pass or FAIL per setting
    argv = harness.build_args(
        args.controller, args.duration_s, args.period_us, args.priority, args.cpu, args.require_rt, args.extra,
        cycles=args.cycles, json_path=args.json_path, dump=args.dump, config=args.config,
        time_scaling=getattr(args, "time_scaling", False),
    )  # fmt: skip
    try:
        exe = harness.find_binary()
    except FileNotFoundError as e:
        print(f"veloce-rt harness: error: {e}", file=sys.stderr)
        return harness.EXIT_RUNTIME_ERROR
    sys.stdout.flush()
    return subprocess.run([str(exe), *argv]).returncode


# --- veloce-rt tune ------------------------------------------------------------------------

TUNE_HELP = "tune PD, PD+FF and Ex-Fast NMPC-PD by one protocol (same budget, tuning set, selection) and write the TOML"


def _args_tune(p: argparse.ArgumentParser) -> None:
    """The options of ``veloce-rt tune``."""
    p.add_argument("--kind", action="append", choices=tuning.TUNED_KINDS, default=None, help="a kind to tune (repeatable; default all)")
    p.add_argument("--trials", type=int, default=200, help="search budget per kind (default 200: every kind's search flattened within it, Fig. 15)")
    p.add_argument("--seed", type=int, default=0, help="sampler seed (default 0)")
    p.add_argument("--chatter-budget", type=float, default=tuning.CHATTER_BUDGET_NM, help=f"selection's chatter budget [N m] (default {tuning.CHATTER_BUDGET_NM})")
    p.add_argument("--workers", type=int, default=2, help="parallel runs per trial (default 2)")
    p.add_argument("--series", choices=tuple(tuning.SERIES), default="8nm",
                   help="8nm: the paper's torque limit and tuning set (default); 40nm: the drives' real torque on fast pick-and-place")  # fmt: skip
    p.add_argument("--out", metavar="FILE", default=None,
                   help="the TOML file to write (default: the package's tuned.toml, or tuned_40nm.toml for --series 40nm)")  # fmt: skip
    p.add_argument("--update", action="store_true",
                   help="with --kind: keep the other kinds of the existing --out file (same protocol) and tune these again, "
                        "starting from the file's best of each as well as from the defaults")  # fmt: skip
    p.add_argument("--start-from", metavar="FILE", default=None,
                   help="start each kind's search from FILE's best of it as well as from the defaults (a former tuning, "
                        "of any protocol: the searches then cannot end worse than those settings score on this one)")  # fmt: skip
    p.add_argument("--no-progress", action="store_true", help="no progress bars")


def cmd_tune(args: argparse.Namespace) -> int:
    """Runs ``veloce-rt tune``; returns the exit code."""
    out = str(tuning.SERIES[args.series].toml) if args.out is None else args.out
    # The numbers first: a bad one must fail before the output check creates a missing folder.
    tuning.require_positive_int(args.trials, "--trials")
    tuning.require_positive_int(args.workers, "--workers")
    # Checked now, not after the whole search: empty (exit 1), a directory, below a file, a
    # directory it cannot be written in (atomic.OutputPathError, exit 4).
    atomic.check_out_file(out, "--out")
    kinds = tuple(args.kind) if args.kind else tuning.TUNED_KINDS
    starts: dict[str, list[dict[str, Any]]] = {}
    if args.update:  # fails now, not after the whole search
        if not args.kind:
            raise ValueError("--update: name the kinds to tune again with --kind")
        # Each kind's search also starts from the file's best of it: a search over a grown space
        # can then not end worse than the file stood (docs/experiments.md, "The tuning").
        old = tuning.load_tuned(out)
        if mismatch := tuning.protocol_mismatch(old, tuning.tuning_protocol("", args.series, args.trials, args.seed, args.chatter_budget), kinds):
            raise ValueError(f"--update: {out} was tuned by another protocol ({', '.join(mismatch)} differ); tune every kind")
        starts = {k: [old[k]["settings"]] for k in kinds if k in old}
    if args.start_from is not None:
        # After a change of the tuning set: a fresh search of the Ex-Fast's eleven dimensions can
        # end far from the basin a former search found (0.557 against 0.205, docs/experiments.md).
        # The start is the search's trial 1, so the written file records it.
        former = tuning.load_tuned(args.start_from)
        for k in kinds:
            if k in former and former[k]["settings"] not in starts.get(k, []):
                starts.setdefault(k, []).append(former[k]["settings"])
    results = tuning.tune_all(kinds, args.trials, args.seed, args.chatter_budget, args.workers, progress=not args.no_progress,
                       series=args.series, starts=starts)  # fmt: skip
    command = f"veloce-rt tune --trials {args.trials} --seed {args.seed} --chatter-budget {args.chatter_budget:g}"
    if args.series != "8nm":
        command += f" --series {args.series}"
    command += f" --out {out}"
    if args.kind:
        command += "".join(f" --kind {k}" for k in kinds)
    if args.start_from is not None:
        command += f" --start-from {args.start_from}"
    if args.update:
        command += " --update"
    path = tuning.write_toml(results, out, command, args.series, update=args.update)
    print(f"tune: wrote {path}")
    return 0


class Subcommand(NamedTuple):
    """One ``veloce-rt`` command: its name, help line, argument adder and runner."""

    name: str
    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]
    description: str | None = None  #: the --help text (default: the help line)


SUBCOMMANDS = [
    Subcommand("demo", DEMO_HELP, _args_demo, cmd_demo),
    Subcommand(
        "reproduce",
        "the paper's experiment end to end: Table III, Fig. 4-12, timing, harness run, report.html",
        _args_reproduce,
        cmd_reproduce,
    ),
    Subcommand("simulate", "one controller on one scenario and plant, any settings", _args_simulate, cmd_simulate),
    Subcommand("compare", "several controllers side by side on one scenario and plant", _args_compare, cmd_compare),
    Subcommand(
        "bench", "per-step computation times of PD and Ex-Fast NMPC-PD at several N_p (median, p99, max)", _args_bench, cmd_bench
    ),
    Subcommand("plot", "re-draw every figure of a result directory from its saved logs, without re-running", _args_plot, cmd_plot),
    Subcommand(
        "sweep",
        "grid or Monte Carlo sweep (plant mismatch, sensors, delay, controller settings) on a process pool or Dask",
        _args_sweep,
        cmd_sweep,
    ),
    Subcommand("timing", TIMING_HELP, _args_timing, cmd_timing, timing.__doc__.split("\n\n")[0]),
    Subcommand("harness", HARNESS_HELP, _args_harness, cmd_harness),
    Subcommand("tune", TUNE_HELP, _args_tune, cmd_tune, tuning.__doc__.split("\n\n")[0]),
]


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``veloce-rt``, one subparser per row of SUBCOMMANDS."""
    parser = Parser(prog="veloce-rt", description="Real-time fast NMPC for the 4-DOF VELOCE parallel robot.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    parser.add_argument("--debug", action="store_true", help=DEBUG_HELP)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=CommandParser)
    for command in SUBCOMMANDS:
        p = sub.add_parser(command.name, help=command.help, description=command.description or command.help)
        command.add_arguments(p)
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help=DEBUG_HELP)
        p.set_defaults(_run=command.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args, unknown = parser.parse_known_args(argv)
    if unknown:
        return unrecognized(f"veloce-rt {args.command}" if args.command else "veloce-rt", unknown)
    if args.command is None:
        print("veloce-rt: error: a command is required; see veloce-rt --help", file=sys.stderr)
        return EXIT_USAGE
    return run_parsed(args.command, args)


if __name__ == "__main__":
    sys.exit(main())
