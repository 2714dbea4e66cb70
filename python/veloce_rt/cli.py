"""The ``veloce-rt`` command line: the one front end of every command.

Each subcommand is a pair of functions registered in ``SUBCOMMANDS``: one adds its arguments
to its parser, the other runs it and returns an exit code. Most pairs are here
(``_args_<name>``, ``cmd_<name>``); ``demo``, ``timing``, ``harness`` and ``tune`` keep theirs in
their own modules. To add a command, write the pair and append a ``Subcommand`` row. ``main``
turns every error into one line and an exit code (EXIT_*). The codes, the parsers and that
error handling live in veloce_rt.command, so that a module run alone (``python -m
veloce_rt.demo``) does not import this front end.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Callable, NamedTuple

from . import demo, harness, timing, tuning
from ._core import VeloceParams, __version__
from .atomic import out_dir_path, write_json, write_text
from .bench import bench, bench_markdown
from .command import (  # noqa: F401 - the exit codes, parsers and types stay veloce_rt.cli's names too
    DEBUG_HELP,
    EXIT_ERROR,
    EXIT_FAULTED,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_OUTPUT,
    EXIT_RUN_STOPPED,
    EXIT_USAGE,
    CommandParser,
    Parser,
    describe_error,
    int_list,
    non_negative_int,
    number_type,
    positive_float,
    positive_int,
    run_parsed,
    unrecognized,
)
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


class Subcommand(NamedTuple):
    """One ``veloce-rt`` command: its name, help line, argument adder and runner."""

    name: str
    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]
    description: str | None = None  #: the --help text (default: the help line)


SUBCOMMANDS = [
    Subcommand("demo", demo.CLI_HELP, demo.add_arguments, demo.cmd_demo),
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
    Subcommand("timing", timing.CLI_HELP, timing.add_arguments, timing.cmd_timing, timing.__doc__.split("\n\n")[0]),
    Subcommand("harness", harness.CLI_HELP, harness.add_arguments, harness.cmd_harness),
    Subcommand("tune", tuning.CLI_HELP, tuning.add_arguments, tuning.cmd_tune, tuning.__doc__.split("\n\n")[0]),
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
