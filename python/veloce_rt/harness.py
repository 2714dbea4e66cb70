"""The real-time harness ``veloce-rt-harness`` from Python.

The harness is a C++ binary (``rt_harness/``, docs/harness.md): it runs a controller against
the plant simulator in a periodic SCHED_FIFO loop and writes a JSON report of wake-up
latency, execution time (TET), jitter and deadline misses. :func:`run` calls it and returns
that report as a dict; :func:`settings_report` builds the controller and the plant without
running the loop (``--dry-run``) and returns their settings. ``veloce-rt harness`` is the
command of :func:`add_arguments` and :func:`cmd_harness` (veloce_rt.cli's registry; :func:`add_cli`
registers the same pair on another parser).

The binary is looked for, in order: ``bin/`` inside this package (where ``pip install .``
puts it), ``$VELOCE_RT_HARNESS``, ``PATH``, and the ``build/*/rt_harness/`` directories of a
source checkout.

Bad arguments raise ``ValueError``; a refused SCHED_FIFO or mlockall under
``require_rt=True`` raises ``PermissionError``; any other failure of the binary raises
:class:`HarnessError`.
"""

from __future__ import annotations

import inspect
import json
import math
import os
import re
import shutil
import subprocess
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from .atomic import ensure_out_dir, output_target, write_text
from .config import CONTROLLER_KINDS, settings_class, split_top_level, tomllib

__all__ = [
    "BINARY_NAME", "CONTROLLERS", "HarnessError", "SWEEP_SETTINGS", "build_args", "find_binary", "run",
    "settings_report", "sweep", "sweep_markdown",
]  # fmt: skip

BINARY_NAME = "veloce-rt-harness"
#: The kinds --controller takes: the baseline "none" (an empty controller and no plant) and
#: every kind of veloce_rt.config (the binary reads the same kinds, aliases and settings:
#: "exfast:horizon=5,delta_max=0.02"; python/tests/test_harness_spec_parity.py).
CONTROLLERS = ("none", *CONTROLLER_KINDS)

# Exit codes of the binary (rt_harness/include/veloce/harness/errors.hpp).
EXIT_OK = 0
EXIT_RUNTIME_ERROR = 1
EXIT_BAD_ARGUMENTS = 2
EXIT_REALTIME_REFUSED = 3
EXIT_HALTED = 4  # the loop ran and was halted: the report says why
EXIT_TRIPPED = 5  # the loop ran until the drives tripped on the following error: report["trip"]

#: The run's length when neither duration_s nor cycles is given [s] (the binary's default).
DEFAULT_DURATION_S = 1.0
#: The longest timeout given to subprocess [s] (its poll() takes milliseconds as a C int: about
#: 24 days); a longer one, or a default from an absurd run length (duration_s=1e300, which the
#: binary refuses at once), waits without a timeout instead of raising OverflowError.
MAX_TIMEOUT_S = 2_000_000.0


class HarnessError(RuntimeError):
    """The binary failed for a reason other than bad arguments or refused real time."""

    def __init__(self, message: str, returncode: int, stderr: str):
        super().__init__(message)
        self.returncode = returncode
        self.stderr = stderr


def _executable(path: Path) -> bool:
    return path.is_file() and os.access(path, os.X_OK)


def find_binary() -> Path:
    """The path of ``veloce-rt-harness``; raises FileNotFoundError naming every place tried."""
    tried: list[str] = []
    packaged = Path(__file__).resolve().parent / "bin" / BINARY_NAME
    if _executable(packaged):
        return packaged
    tried.append(str(packaged))
    env = os.environ.get("VELOCE_RT_HARNESS")
    if env:
        if _executable(Path(env)):
            return Path(env)
        tried.append(f"$VELOCE_RT_HARNESS={env}")
    on_path = shutil.which(BINARY_NAME)
    if on_path:
        return Path(on_path)
    tried.append("PATH")
    # A source checkout: python/veloce_rt/harness.py -> the repository root, or the cwd.
    roots = [Path(__file__).resolve().parents[2], Path.cwd()]
    candidates = [p for root in roots for p in root.glob(f"build/*/rt_harness/{BINARY_NAME}") if _executable(p)]
    if candidates:
        return max(candidates, key=lambda p: p.stat().st_mtime)
    tried.extend(str(root / "build" / "*" / "rt_harness" / BINARY_NAME) for root in roots)
    raise FileNotFoundError(f"{BINARY_NAME} not found; tried: " + ", ".join(tried))


# Python types the binary cannot see (it reads text): checked here, before formatting. Every
# value and range is the binary's to check (its message then names the keyword given here).
def _whole(name: str, value: Any) -> str:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"{name} must be a whole number, got {value!r}")
    return str(value)


def _number(name: str, value: Any) -> str:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{name} must be a number, got {value!r}")
    return repr(float(value))


def _flag(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return value


def _spec_value(value: Any) -> str:
    """A setting's value in the spec language (TOML syntax): 5, 0.02, true, [1, 2, 3, 4], "text".
    None is inf, as for the Python classes (a setting that allows infinity: no limit)."""
    if value is None:
        return "inf"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value) if not (isinstance(value, float) and math.isinf(value)) else ("inf" if value > 0 else "-inf")
    if hasattr(value, "tolist"):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_spec_value(v) for v in value) + "]"
    return json.dumps(str(value))


def controller_spec(controller: str, settings: Mapping[str, Any] | None = None) -> str:
    """``KIND[:name=value,...]`` for ``--controller``: the kind (and settings) as given, plus the
    settings dict in the spec language. The binary checks the kind, the names and the values."""
    if not isinstance(controller, str):
        raise ValueError(f"controller must be a str such as 'exfast:horizon=5', got {controller!r}")
    if settings is not None and not isinstance(settings, Mapping):
        raise TypeError(f"settings must be a dict such as {{'horizon': 5}}, got {type(settings).__name__} {settings!r}")
    if not settings:
        return controller
    extra = ",".join(f"{k}={_spec_value(v)}" for k, v in settings.items())
    return f"{controller},{extra}" if ":" in controller else f"{controller}:{extra}"


def build_args(
    controller: str = "exfast",
    duration_s: float | None = None,
    period_us: int = 100,
    priority: int = 80,
    cpu: int | None = None,
    require_rt: bool = False,
    extra_args: Sequence[str] = (),
    *,
    cycles: int | None = None,
    policy_overrun: str = "skip",
    ignore_first: int = 0,
    halt_after_misses: int = 0,
    on_fault: str = "continue",
    cpu_dma_latency_us: int | None = None,
    json_path: os.PathLike | None = None,
    dump: os.PathLike | None = None,
    config: os.PathLike | None = None,
    settings: Mapping[str, Any] | None = None,
    time_scaling: bool = False,
) -> list[str]:
    """The command line :func:`run` passes to the binary (without the binary). Only the Python
    types are checked here (ValueError naming the argument); the binary checks the rest, and
    :func:`run` reports its message with these arguments' names.

    controller is ``KIND[:name=value,...]`` as ``--controller`` takes it (e.g.
    ``"exfast:horizon=5,delta_max=0.02"``, ``"pd_observer"``), settings more of them as a dict,
    config a TOML file (``--config``: an experiment file's [controller]/[plant], or the tuned
    file's [KIND.settings]). duration_s or cycles sets the run's length (neither: 1 s); both
    are refused, as the binary refuses --duration-s with --cycles (one would be dropped).
    time_scaling runs the time-scaling governor (``--time-scaling``, docs/harness.md section 4c;
    a config's [time_scaling] table turns it on too): the run then covers duration_s of path
    time and lasts longer by what the governor loses; the report's ``time_scaling`` object has
    its figures."""
    args = ["--controller", controller_spec(controller, settings)]
    if config is not None:
        args += ["--config", os.fspath(config)]
    if cycles is not None and duration_s is not None:
        raise ValueError(f"give duration_s or cycles, not both (got duration_s={duration_s!r}, cycles={cycles!r})")
    if cycles is not None:
        args += ["--cycles", _whole("cycles", cycles)]
    else:
        args += ["--duration-s", _number("duration_s", DEFAULT_DURATION_S if duration_s is None else duration_s)]
    args += ["--period-us", _whole("period_us", period_us)]
    args += ["--priority", _whole("priority", priority)]
    if cpu is not None:
        args += ["--cpu", _whole("cpu", cpu)]
    if _flag("require_rt", require_rt):
        args.append("--require-rt")
    if _flag("time_scaling", time_scaling):
        args.append("--time-scaling")
    args += ["--policy-overrun", str(policy_overrun)]
    args += ["--ignore-first", _whole("ignore_first", ignore_first)]
    args += ["--halt-after-misses", _whole("halt_after_misses", halt_after_misses)]
    args += ["--on-fault", str(on_fault)]
    if cpu_dma_latency_us is not None:
        args += ["--cpu-dma-latency", _whole("cpu_dma_latency_us", cpu_dma_latency_us)]
    if json_path is not None:
        args += ["--json", os.fspath(json_path)]
    if dump is not None:
        args += ["--dump", os.fspath(dump)]
    if isinstance(extra_args, (str, bytes)) or not all(isinstance(a, str) for a in extra_args):
        raise ValueError(f"extra_args must be a sequence of strings, got {extra_args!r}")
    return args + list(extra_args)


#: The binary's option of each keyword of build_args (for its messages).
_OPTION_OF = {
    "controller": "--controller", "config": "--config", "cycles": "--cycles", "duration_s": "--duration-s",
    "period_us": "--period-us", "priority": "--priority", "cpu": "--cpu", "require_rt": "--require-rt",
    "policy_overrun": "--policy-overrun", "ignore_first": "--ignore-first", "halt_after_misses": "--halt-after-misses",
    "on_fault": "--on-fault", "cpu_dma_latency_us": "--cpu-dma-latency", "json_path": "--json", "dump": "--dump",
    "time_scaling": "--time-scaling",
}  # fmt: skip


def _python_names(message: str, given: Sequence[str]) -> str:
    """The binary's message with its options named as the keywords the caller gave
    ('--period-us must lie in ...' -> 'period_us must lie in ...')."""
    for keyword in given:
        option = _OPTION_OF.get(keyword)
        if option:
            message = re.sub(re.escape(option) + r"(?![\w-])", keyword, message)
    return message


def _message(stderr: str) -> str:
    """The binary's message without its "veloce-rt-harness: error: " prefix: the exception's text
    then starts with the option (keyword) it blames."""
    lines = [line.removeprefix(f"{BINARY_NAME}: ").removeprefix("error: ") for line in stderr.strip().splitlines()]
    return "\n".join(lines) or "(no message)"


def _given(args: tuple, kwargs: Mapping[str, Any]) -> list[str]:
    """The keywords of build_args whose options the command line carries (for messages)."""
    bound = inspect.signature(build_args).bind(*args, **kwargs)
    bound.apply_defaults()
    a = bound.arguments
    given = ["controller", "cycles" if a["cycles"] is not None else "duration_s", "period_us", "priority",
             "require_rt", "policy_overrun", "ignore_first", "halt_after_misses", "on_fault"]  # fmt: skip
    return (given + [k for k in ("cpu", "cpu_dma_latency_us", "dump", "config") if a[k] is not None]
            + (["time_scaling"] if a["time_scaling"] else []))  # fmt: skip


def _call(exe: Path, args: list[str], given: Sequence[str], timeout: float) -> subprocess.CompletedProcess:
    """Runs the binary; its exit codes as the exceptions of :func:`run`. A binary that cannot be
    started is the binary argument's fault, a run cut short by the timeout the timeout's."""
    if not exe.is_file() or not os.access(exe, os.X_OK):
        raise ValueError(f"binary {os.fspath(exe)}: not an executable file; build it (cmake) or give the path of {BINARY_NAME}")
    try:
        proc = subprocess.run([str(exe), *args], capture_output=True, text=True,
                              timeout=timeout if timeout <= MAX_TIMEOUT_S else None)  # fmt: skip
    except subprocess.TimeoutExpired:
        raise ValueError(f"timeout={timeout:g}: {BINARY_NAME} did not finish within {timeout:g} s (killed); give a longer "
                         "timeout, or none (the run's length plus a minute)") from None
    except OSError as e:  # not an executable format, permissions changed in between
        raise ValueError(f"binary {os.fspath(exe)}: cannot be run ({e.strerror or e})") from None
    if proc.returncode == EXIT_BAD_ARGUMENTS:
        raise ValueError(_python_names(_message(proc.stderr), given))
    if proc.returncode == EXIT_REALTIME_REFUSED:
        raise PermissionError(_message(proc.stderr))
    if proc.returncode not in (EXIT_OK, EXIT_HALTED, EXIT_TRIPPED):
        raise HarnessError(f"{BINARY_NAME} exited with {proc.returncode}: {_message(proc.stderr)}", proc.returncode,
                           proc.stderr)  # fmt: skip
    return proc


def _check_output(name: str, path: Any) -> None:
    """ValueError naming the keyword for an output path the binary cannot write (a directory, a
    missing folder), before the run: its exit 1 would be a HarnessError after it."""
    if path is None:
        return
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"{name} must be a path (str or os.PathLike), got {type(path).__name__} {path!r}")
    if not os.fspath(path):
        raise ValueError(f"{name} is empty; give a file name")
    try:
        target = output_target(path)[0]
    except OSError as e:  # a symlink loop, a socket or a block device
        raise ValueError(f"{name} {os.fspath(path)}: {e.strerror or e}") from None
    if target.is_dir():
        raise ValueError(f"{name} {os.fspath(path)}: is a directory; give a file name")
    if not target.parent.is_dir():
        raise ValueError(f"{name} {os.fspath(path)}: the folder {os.fspath(target.parent)} does not exist or is not a folder")


def _time_factor(flag: bool, config: Any) -> float:
    """How many times its path time a run may last: 1 without the time-scaling governor, else its
    max_time_factor (the config's [time_scaling] table, default 4); for run's default timeout."""
    table: Any = None
    if config is not None:
        try:
            with open(config, "rb") as f:
                table = tomllib.load(f).get("time_scaling")
        except (OSError, tomllib.TOMLDecodeError):  # the binary says what is wrong with it
            table = None
    if not isinstance(table, dict):
        table = None
    if not flag and (table is None or table.get("enabled", True) is False):
        return 1.0
    factor = (table or {}).get("max_time_factor", 4.0)
    return float(factor) if isinstance(factor, (int, float)) and 1.0 <= factor <= 100.0 else 100.0


def run(*args: Any, binary: os.PathLike | None = None, timeout: float | None = None, **kwargs: Any) -> dict[str, Any]:
    """Runs the harness and returns its JSON report as a dict (schema in docs/harness.md).

    The arguments are those of :func:`build_args` (one signature: controller, duration_s,
    period_us, priority, cpu, require_rt, extra_args, then cycles, policy_overrun, ...,
    json_path, dump, config, settings), plus binary (default :func:`find_binary`) and timeout.
    priority=0 runs under SCHED_OTHER (no privileges needed); a refused SCHED_FIFO or
    mlockall is a warning in ``report["realtime"]["warnings"]`` unless require_rt is set.
    extra_args go to the binary as they are (e.g. ``("--inject-nan-at-s", "0.5")``).
    A run halted by halt_after_misses or on_fault="halt" still returns its report
    (``report["cycles"]["halted"]``), and so does one that the drives' following-error trip
    stopped (the plant's following_error_limit, 3 degrees on ``[plant] realistic``; the binary
    exits 5): ``report["trip"]["tripped"]`` with its cycle, time, joint and following error.
    timeout defaults to the run's length plus a minute.
    controller, settings and config: see :func:`build_args` (``run("exfast:horizon=5")``,
    ``run("exfast", config=tuned_toml)``); the report echoes every setting the controller ran
    and every parameter of its model.
    """
    if timeout is not None and (isinstance(timeout, bool) or not isinstance(timeout, (int, float))
                                or not math.isfinite(timeout) or timeout <= 0):
        raise ValueError(f"timeout must be a positive number of seconds (or None), got {timeout!r}")
    json_path = kwargs.pop("json_path", None)
    _check_output("json_path", json_path)
    _check_output("dump", kwargs.get("dump"))  # keyword-only in build_args
    argv = build_args(*args, **kwargs)
    given = _given(args, kwargs) + (["json_path"] if json_path is not None else [])
    bound = inspect.signature(build_args).bind(*args, **kwargs)
    bound.apply_defaults()
    cycles, period_us, duration_s = (bound.arguments[k] for k in ("cycles", "period_us", "duration_s"))
    if binary is not None and not isinstance(binary, (str, os.PathLike)):
        raise TypeError(f"binary must be a path (str or os.PathLike), got {type(binary).__name__} {binary!r}")
    exe = Path(binary) if binary is not None else find_binary()
    run_s = cycles * period_us * 1e-6 if cycles is not None else float(DEFAULT_DURATION_S if duration_s is None else duration_s)
    run_s = run_s if math.isfinite(run_s) and run_s > 0 else 0.0
    # A governed run lasts up to max_time_factor times its path time (the binary bounds it by 100).
    run_s *= _time_factor(bound.arguments["time_scaling"] is True or "--time-scaling" in argv, bound.arguments["config"])
    # A device or FIFO (/dev/null, a pipe) cannot be read back: the binary writes the report to
    # a temporary file, which is parsed and then written through to json_path.
    direct = json_path is not None and output_target(json_path)[1]
    dump = bound.arguments["dump"]
    if direct and dump is not None and os.path.realpath(dump) == os.path.realpath(json_path):
        raise ValueError(f"json_path and dump name the same file ({os.fspath(json_path)}); give two paths")
    with tempfile.TemporaryDirectory(prefix="veloce-harness-") as tmp:
        report_path = Path(json_path) if json_path is not None and not direct else Path(tmp) / "report.json"
        _call(exe, [*argv, "--json", str(report_path), "--quiet"], given, timeout or run_s + 60.0)
        text = report_path.read_text(encoding="utf-8")
        if direct:
            write_text(json_path, text)
        return json.loads(text)


# run's signature for help() and IDEs: build_args' keywords, then binary and timeout.
run.__signature__ = inspect.Signature(  # type: ignore[attr-defined]
    [*inspect.signature(build_args).parameters.values(),
     inspect.Parameter("binary", inspect.Parameter.KEYWORD_ONLY, default=None),
     inspect.Parameter("timeout", inspect.Parameter.KEYWORD_ONLY, default=None)],
    return_annotation=dict,
)  # fmt: skip


def settings_report(
    controller: str = "exfast",
    settings: Mapping[str, Any] | None = None,
    config: os.PathLike | None = None,
    period_us: int = 100,
    binary: os.PathLike | None = None,
) -> dict[str, Any]:
    """The controller and the plant the binary would run, built and validated but not run
    (``veloce-rt-harness --dry-run``): ``{"controller": {name, kind, settings, model},
    "plant": ...}``, the report's objects. Bad settings raise ValueError with the binary's
    message."""
    argv = ["--controller", controller_spec(controller, settings), "--period-us", _whole("period_us", period_us)]
    if config is not None:
        argv += ["--config", os.fspath(config)]
    exe = Path(binary) if binary is not None else find_binary()
    proc = _call(exe, [*argv, "--dry-run"], ["controller", "period_us", "config"], 60.0)
    return json.loads(proc.stdout)


# --- sweeps: one setting over several values, each in the real-time loop ----------------

#: Settings with an option of their own in the binary (any other setting of the controller is
#: swept through its --controller spec, NAME=VALUE).
SWEEP_SETTINGS = {"horizon": "--horizon", "time_budget_us": "--time-budget-us"}


def _parse_sweep(spec: str) -> tuple[str, list[str]]:
    """``"horizon=1,5,10,20"`` -> ("horizon", ["1", "5", "10", "20"]). The values are split on
    commas outside brackets (``delta_max=[0.02,0.02,0.02,0.02],0.05``)."""
    if not isinstance(spec, str) or "=" not in spec:
        raise ValueError(f"sweep: expected SETTING=V1,V2,... (e.g. horizon=1,5,10,20), got {spec!r}")
    name, _, values = spec.partition("=")
    name = name.strip().replace("-", "_")
    if not name:
        raise ValueError(f"sweep: expected SETTING=V1,V2,..., got {spec!r}")
    items = split_top_level(values)  # the spec language's splitter
    if not items:
        raise ValueError(f"sweep: no values for {name}")
    return name, items


def _applied(settings: Mapping[str, Any], setting: str, kind: str) -> Any:
    """The value a report's settings (nested, C++ names) hold for a flat keyword or a path.
    The keyword's path comes from the schema of the kind's settings class ("none" has none)."""
    leaves = settings_class(kind).schema() if kind in CONTROLLER_KINDS else ()
    paths = [setting] + [leaf["path"] for leaf in leaves if leaf["keyword"] == setting]
    for path in paths:
        node: Any = settings
        for part in path.split("."):
            node = node.get(part) if isinstance(node, Mapping) else None
        if node is not None:
            return node
    return None


def _sweep_row(setting: str, value: str, report: dict[str, Any], baseline: dict[str, Any]) -> dict[str, Any]:
    period = float(report["config"]["period_us"])
    tet, dl = report["tet_us"], report["deadline"]
    counts = report.get("controller_stats", {}).get("status_counts", {})
    iters = report.get("controller_stats", {}).get("iterations", {})
    counted = max(1, int(report["cycles"]["counted"]))
    base_misses = int(baseline["deadline"]["misses"])
    base_rate = base_misses / max(1, int(baseline["cycles"]["counted"]))
    # Pass: the step fits the period with margin at p99.9 and the loop misses no more deadlines
    # than the empty loop does on this machine (at the same rate, plus one per thousand).
    passed = tet["p99_9"] < period and dl["misses"] / counted <= base_rate + 1e-3
    controller = report.get("controller", {})
    applied = _applied(controller.get("settings", {}), setting, controller.get("kind", ""))
    return {
        setting: value,
        "applied": applied,
        "cycles": counted,
        "tet_p50_us": tet["p50"],
        "tet_p99_9_us": tet["p99_9"],
        "tet_max_us": tet["max"],
        "misses": int(dl["misses"]),
        "miss_rate": dl["misses"] / counted,
        "baseline_misses": base_misses,
        "baseline_miss_rate": base_rate,
        "iterations_mean": iters.get("mean"),
        "iterations_max": iters.get("max"),
        "ok_steps": counts.get("ok", 0),
        "max_iterations_steps": counts.get("max_iterations", 0),
        "time_limit_steps": counts.get("time_limit", 0),
        "period_us": period,
        "pass": bool(passed),
    }


def sweep(
    spec: str = "horizon=1,5,10,20",
    controller: str = "exfast",
    duration_s: float = 1.0,
    period_us: int = 100,
    priority: int = 80,
    cpu: int | None = None,
    require_rt: bool = False,
    out: os.PathLike | None = None,
    binary: os.PathLike | None = None,
    cpu_dma_latency_us: int | None = None,
    config: os.PathLike | None = None,
) -> dict[str, Any]:
    """Runs the empty-loop baseline, then ``controller`` once per value of the swept setting,
    each in the SCHED_FIFO loop, and returns ``{"setting", "baseline", "rows"}``: per value the
    TET p50/p99.9/max, deadline misses against the baseline's, iterations, the steps per solver
    status (time_limit counted) and pass/fail against the period. With ``out`` (a directory) it
    writes ``sweep_<setting>.json`` and ``sweep_<setting>.md`` there."""
    setting, values = _parse_sweep(spec)
    out_dir = ensure_out_dir(out, "out") if out is not None else None  # refused before the runs: empty, a file, read-only
    common = dict(duration_s=duration_s, period_us=period_us, priority=priority, cpu=cpu, require_rt=require_rt,
                  binary=binary, cpu_dma_latency_us=cpu_dma_latency_us, config=config)  # fmt: skip
    baseline = run("none", **{**common, "config": None})  # type: ignore[arg-type]
    rows = []
    for value in values:
        try:
            if setting in SWEEP_SETTINGS and ":" not in controller:
                report = run(controller, extra_args=(SWEEP_SETTINGS[setting], value), **common)  # type: ignore[arg-type]
            else:  # any setting, through the spec: the binary checks name and value
                sep = "," if ":" in controller else ":"
                report = run(f"{controller}{sep}{setting}={value}", **common)  # type: ignore[arg-type]
        except ValueError as e:
            raise ValueError(f"sweep {setting}={value}: {e}") from None
        rows.append(_sweep_row(setting, value, report, baseline))
    result = {
        "setting": setting,
        "controller": controller,
        "period_us": period_us,
        "duration_s": duration_s,
        "baseline": {"tet_us": baseline["tet_us"], "latency_us": baseline["latency_us"], "deadline": baseline["deadline"]},
        "realtime": baseline.get("realtime", {}),
        "rows": rows,
    }
    if out_dir is not None:
        # Through veloce_rt.atomic, as every other output: no half-written table on a full disk,
        # a symlink's target written, a device written through.
        write_text(out_dir / f"sweep_{setting}.json", json.dumps(result, indent=2))
        write_text(out_dir / f"sweep_{setting}.md", sweep_markdown(result))
    return result


def sweep_markdown(result: dict[str, Any]) -> str:
    """The sweep as a markdown table."""
    setting = result["setting"]
    base = result["baseline"]
    lines = [
        f"Sweep of {setting} ({result['controller']}, {result['duration_s']} s per setting, period "
        f"{result['period_us']} us, {result['realtime'].get('policy', '?')}). Empty-loop baseline: latency p99.9 "
        f"{base['latency_us']['p99_9']:.1f} us, {base['deadline']['misses']} misses.",
        "",
        f"| {setting} | TET p50 [us] | TET p99.9 [us] | TET max [us] | misses (baseline) | iterations mean / max "
        "| ok / max_iter / time_limit steps | pass |",
        "|---|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in result["rows"]:
        mean = r["iterations_mean"]
        lines.append(
            f"| {r[setting]} | {r['tet_p50_us']:.2f} | {r['tet_p99_9_us']:.2f} | {r['tet_max_us']:.1f} | "
            f"{r['misses']} ({r['baseline_misses']}) | {mean if mean is None else f'{mean:.2f}'} / {r['iterations_max']} | "
            f"{r['ok_steps']} / {r['max_iterations_steps']} / {r['time_limit_steps']} | "
            f"{'pass' if r['pass'] else 'FAIL'} |"
        )
    lines += ["", "pass: TET p99.9 below the period and a miss rate at most the baseline's + 0.1 %.", ""]
    return "\n".join(lines)
