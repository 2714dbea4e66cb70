#!/usr/bin/env python3
"""An adversarial audit of veloce-rt: generated API calls, CLI invocations and harness runs,
each guarded by a timeout, classified by outcome (issue 22, "Reliability, round two").

Usage (from the repository root, with the package installed in .venv):

    .venv/bin/python scripts/audit.py                      # 4000 API calls, 200 CLI, 150 harness cases
    .venv/bin/python scripts/audit.py --api 400 --cli 20 --harness 15 --seed 3   # a quick one
    .venv/bin/python scripts/audit.py --json audit.json    # every case and its outcome, as JSON

Cases are drawn from one seeded random generator per family (``--seed``, default 0): the same
seed and the same commit give the same cases. Every case is run

- API: in a worker process (this script with ``--worker``) that regenerates the case from its
  number and reports one JSON line; the parent gives each call ``--timeout`` seconds and
  restarts the worker after a crash (a signal) or a hang (it is killed);
- CLI: ``veloce-rt ...`` in a subprocess with the timeout;
- harness: ``veloce-rt-harness ...`` in a subprocess with the timeout, always ``--priority 0``
  and runs of at most 0.2 s.

Outcome classes (the summary counts each):

    ok               a valid result (finite numbers, the documented shape, no fault hidden)
    clean_error      bad input refused: ValueError/TypeError naming the argument (API), or a
                     documented non-zero exit code with one error line (CLI, harness)
    silently_wrong   a result that should not be: bad input accepted (a string, a bool or a
                     one-element list for a number, a non-finite value), a run that faulted or
                     tripped but reports success, an exit 0 with an error on stderr
    silent_nan       a NaN (or infinity) in a result that reports success
    internal_error   another exception, exit 70, a traceback, or an error of several lines
    destroyed_file   an output path that was a device, a FIFO or a symlink was replaced
    crash            killed by a signal
    hang             did not finish within the timeout

Output paths that are devices are private nodes (mknod of /dev/null's numbers in a temporary
folder) when this user may create them, never /dev/null itself; FIFOs get a reader thread.
Exit status: 0 when nothing is silently wrong, a silent NaN, an internal error, a destroyed
file, a crash or a hang; 1 otherwise. docs/reliability.md records the measured summaries.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import random
import select
import shutil
import stat
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from pathlib import Path

CLASSES = ["ok", "clean_error", "silently_wrong", "silent_nan", "internal_error", "destroyed_file", "crash", "hang"]
BAD_CLASSES = CLASSES[2:]
CLI_CODES = {0, 1, 2, 3, 4, 5}  # docs/experiments.md, "Exit codes" (70 and 130 excluded)
HARNESS_CODES = {0, 1, 2, 3, 4}  # docs/harness.md, section 3


# --- special output paths --------------------------------------------------------------------


class Specials:
    """A temporary folder with a regular file, a private device node, a FIFO (with a reader) and
    a symlink; ``destroyed()`` lists those that are no longer what they were."""

    def __init__(self, root: Path):
        self.root = root
        self.file = root / "afile.txt"
        self.file.write_text("keep me")
        self.device = root / "null"
        try:
            os.mknod(self.device, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
        except (OSError, AttributeError):
            self.device = None
        self.fifo = root / "fifo"
        os.mkfifo(self.fifo)
        self._stop = False
        self._reader = threading.Thread(target=self._drain, daemon=True)
        self._reader.start()
        self.link = root / "link.json"
        self.link.symlink_to(root / "link-target.json")

    def _drain(self) -> None:
        while not self._stop:
            try:
                fd = os.open(self.fifo, os.O_RDONLY | os.O_NONBLOCK)
            except OSError:
                return
            try:
                while not self._stop:
                    r, _, _ = select.select([fd], [], [], 0.05)
                    if r and not os.read(fd, 65536):
                        time.sleep(0.01)
            except OSError:
                pass
            finally:
                os.close(fd)

    def close(self) -> None:
        self._stop = True
        self._reader.join(timeout=1)

    def path(self, token: str) -> str:
        table = {
            "@out": self.root / "out", "@file": self.file, "@device": self.device or self.root / "no-device",
            "@fifo": self.fifo, "@link": self.link, "@missing": self.root / "no" / "such", "@sub": self.file / "sub",
            "@root": self.root, "@json": self.root / "report.json", "@csv": self.root / "dump.csv",
            "@npy": self.root / "dump.npy", "@txt": self.root / "dump.txt", "@toml": self.root / "ok.toml",
            "@badtoml": self.root / "bad.toml", "@deep": self.root / "deep.toml",
        }  # fmt: skip
        return str(table[token]) if token in table else token

    def destroyed(self) -> list[str]:
        gone = []
        if self.device is not None and not stat.S_ISCHR(os.lstat(self.device).st_mode):
            gone.append("device")
        if not stat.S_ISFIFO(os.lstat(self.fifo).st_mode):
            gone.append("fifo")
        if not self.link.is_symlink():
            gone.append("symlink")
        if not self.file.is_file():
            gone.append("file")
        return gone


def _prepare_tomls(sp: Specials) -> None:
    Path(sp.path("@toml")).write_text("[controller]\nkind = 'pd'\nkp = 100.0\n[scenario]\npreset = 'short'\n")
    Path(sp.path("@badtoml")).write_text("[controller\nkind = 3\n")
    Path(sp.path("@deep")).write_text("x = " + "[" * 5000 + "]" * 5000 + "\n")


def _resolve(argv: list[str], sp: Specials) -> list[str]:
    out = []
    for a in argv:
        if a.startswith("@"):
            out.append(sp.path(a))
        elif "=@" in a:
            k, v = a.split("=@", 1)
            out.append(f"{k}={sp.path('@' + v)}")
        else:
            out.append(a)
    return out


def _has_nan_json(text: str) -> bool:
    found = []
    json.loads(text, parse_constant=lambda t: found.append(t))
    return bool(found)


def _nan_in_outputs(root: Path) -> str | None:
    import re

    nan = re.compile(r"\bnan\b", re.IGNORECASE)
    for f in root.rglob("*"):
        try:
            if f.is_symlink() or not f.is_file():
                continue
            if f.suffix == ".json" and _has_nan_json(f.read_text()):
                return str(f)
            if f.suffix == ".md" and nan.search(f.read_text()):
                return str(f)
        except (OSError, ValueError, UnicodeDecodeError):
            continue
    return None


def _faults_in_outputs(root: Path) -> bool:
    """Whether a written table shows a run with fault steps (compare.json, simulate.json)."""
    for f in root.rglob("*.json"):
        try:
            data = json.loads(f.read_text())
        except (OSError, ValueError, UnicodeDecodeError):
            continue
        rows = data.get("rows") if isinstance(data, dict) else None
        for r in rows if isinstance(rows, list) else []:
            if isinstance(r, dict) and isinstance(r.get("faults"), (int, float)) and r["faults"] > 0:
                return True
    return False


# --- CLI cases ---------------------------------------------------------------------------------

NUMBERS = ["0.03", "0.01", "0.02", "0", "-1", "nan", "inf", "1e-9", "abc", "", "0x10", "1,2", "[1]", "1e308"]
#: Option values of veloce-rt, the first three of each valid (cli_case draws them 3 times in 4).
CLI_POOLS = {
    "--controller": ["pd", "exfast", "pd_observer", "exfast:horizon=2", "pd_ff", "pd:label='x'", "pd:kp=[1.0]",
                     "pd:kp=abc", "nosuch", "", "pd:max_joint_velocity=0.001", "pd:kp=1e308", "pd:kp=nan", "pd:[[[[",
                     "exfast:horizon=0", "exfast:observer_damping=1e3", "pd:kp=" + "[" * 3000],
    "--set": ["kp=100", "kd=20", "max_joint_velocity=0.001", "kp=-1", "kp='x'", "nosuch=1", "kp", "=1", "kp=[1]",
              "kp=inf", "kd=1e308", "kp=true"],
    "--model": ["plate_mass=0.3", "payload_mass=0.1", "actuator_inertia=0.01", "plate_mass=-1", "plate_mass=1e308",
                "nosuch=1", "plate_mass=[1]"],
    "--plant": ["payload_mass=0.1", "encoder_counts_per_rev=0", "one_period_delay=true", "period=0", "payload_mass=-1",
                "velocity_filter_hz=1e308", "nosuch=2", "payload_mass='a'", "substeps=0", "payload_mass=[0.1]",
                "payload_mass=nan", "torque_bandwidth_hz=1e308", "structural_mode_hz=1e308"],
    "--robot": ["plate_mass=0.3", "plate_mass=0.35", "arm_length=0.38", "plate_mass=0", "arm_length=-1", "nosuch=1",
                "screw_lead=1e308", "upper_offset=-1"],
    "--robot-error": ["actuator_inertia=0.1", "arm_inertia=-0.1", "plate_mass=0.05", "actuator_inertia=-2",
                      "actuator_inertia=nan", "nosuch=0.1"],
    "--scenario": ["short", "paper", "contour", "pick_and_place", "bogus", ""],
    "--waypoints": ["0,0,-580,0; 0,0,-600,0", "0,0,-580,0; 10,0,-600,5; 0,0,-590,0", "0 0 -580 0; 0 0 -610 0", "",
                    "1,2,3", "a,b,c,d", "0,0,-580,0;;", "1e308,0,-580,0; 0,0,-600,0", "nan,0,-580,0; 0,0,-600,0"],
    "--move-time": ["0.1", "0.2", "0.05", "0", "-1", "nan", "x", "1e308"],
    "--dwell": ["0.1", "0.2", "0.05", "0", "inf", "x"],
    "--duration": NUMBERS,
    "--seed": ["0", "3", "7", "-1", "1.5", "x", "99999999999999999999999"],
    "--out": ["@out", "@link", "@out", "@file", "@device", "@fifo", "", "@sub", "@root"],
    "--log-every": ["1", "5", "2", "0", "x"],
    "--config": ["@toml", "@toml", "@toml", "@badtoml", "@deep", "@missing", "@file", "@device", "@root"],
    "--plant-seed": ["0", "4", "2", "-1", "x"],
}  # fmt: skip
CLI_FLAGS = ["--ideal-plant", "--ideal-sensors", "--realistic", "--bogus", "positional", "--"]


def cli_case(rng: random.Random) -> list[str]:
    command = rng.choice(["simulate", "simulate", "compare", "bench", "sweep", "plot", "demo", "harness"])
    options: list[str] = []
    pools = dict(CLI_POOLS)
    if command == "bench":
        pools = {k: v for k, v in pools.items() if k not in ("--controller", "--model", "--log-every")}
        pools["--horizons"] = ["1", "1,2", "2", "1,,5", "0", "x", ""]
    if command == "sweep":
        pools = {k: pools[k] for k in ("--duration", "--seed", "--out", "--config", "--plant", "--move-time")}
        pools["--param"] = ["plant.payload_mass=0,0.1", "reference.kp=100,200", "plant.payload_mass=uniform(0,0.1)",
                            "bogus", "plant.nosuch=1", "plant.payload_mass=", "plant.payload_mass=0:0.1:0",
                            "candidate.horizon=1,0", "error.actuator_inertia=normal(0,0.1)", "controller.kp=1,2"]  # fmt: skip
        pools["--samples"] = ["0", "2", "1", "-1", "x"]
    for _ in range(rng.randint(0, 5)):
        if rng.random() < 0.1:
            options.append(rng.choice(CLI_FLAGS))
            continue
        name = rng.choice(sorted(pools))
        # The first three values of a pool are valid: drawn 3 times in 4, so that the runs
        # behind a valid command line are audited too.
        value = rng.choice(pools[name][:3] if rng.random() < 0.75 else pools[name])
        options += [f"{name}={value}"] if rng.random() < 0.15 else [name, value]
    if command == "simulate":
        return ["simulate", "--no-progress", "--no-figures", "--duration", "0.03", "--controller", "pd", *options]
    if command == "compare":
        options = [o for o in options if o != "--controller" and not o.startswith("--controller=")]
        return ["compare", "pd", "--no-progress", "--no-figures", "--duration", "0.03", *options]
    if command == "bench":
        return ["bench", "--no-progress", "--duration", "0.03", "--horizons", "1", *options]
    if command == "sweep":
        return ["sweep", "--no-progress", "--workers", "1", "--duration", "0.03", "--out", "@out",
                "--param", "plant.payload_mass=0", *options]  # fmt: skip
    if command == "plot":
        return ["plot", rng.choice(["@missing", "@file", "@root", "@device", "", "@link", "/etc", "/proc/self"])]
    if command == "harness":
        extra = rng.choice([[], ["--controller", "bogus"], ["--period-us", "9"], ["--json", "@device"],
                            ["--json", "@link"], ["--cycles", "20"], ["--dump", "@txt"], ["--", "--bogus"]])  # fmt: skip
        return ["harness", "--priority", "0", "--duration-s", "0.01", *extra]
    d = rng.choice(["0.01", "0", "-1", "nan", "x"])
    p = rng.choice(["0.005", "0", "inf", "x"])
    return ["demo", "--duration", d, "--print-every", p]


def _error_lines(stderr: str, code: int) -> list[str]:
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    if code == 2 and lines and lines[0].startswith("usage:") and lines[-1].startswith("veloce-rt"):
        lines = lines[-1:]  # argparse's usage block above its one error line (issue 22, item 10)
    return [ln for ln in lines if ": warning: " not in ln]


def _run_among_specials(command: str, argv: list[str], timeout: float, tmp: str) -> tuple[list[str], subprocess.CompletedProcess | None, dict | None]:
    """Runs `command` with argv in the case's folder of special outputs (Specials): the argv as
    run, the process, and the outcome that ends the case whatever the command (a hang, a
    destroyed file, a crash), or None."""
    sp = Specials(Path(tmp))
    _prepare_tomls(sp)
    real = _resolve(argv, sp)
    try:
        proc = subprocess.run([command, *real], capture_output=True, text=True, timeout=timeout, cwd=tmp,
                              stdin=subprocess.DEVNULL)  # fmt: skip
    except subprocess.TimeoutExpired:
        sp.close()
        return real, None, {"outcome": "hang", "detail": f"no exit within {timeout:g} s"}
    gone = sp.destroyed()
    sp.close()
    if gone:
        return real, proc, {"outcome": "destroyed_file", "detail": f"replaced: {gone}", "code": proc.returncode}
    if proc.returncode < 0:
        return real, proc, {"outcome": "crash", "detail": f"signal {-proc.returncode}", "code": proc.returncode}
    return real, proc, None


def run_cli_case(argv: list[str], timeout: float, script: str) -> dict:
    with tempfile.TemporaryDirectory(prefix="audit-cli-") as tmp:
        real, proc, ended = _run_among_specials(script, argv, timeout, tmp)
        if ended is not None:
            return ended
        code, err = proc.returncode, proc.stderr
        if code == 70 or "Traceback" in err or code not in CLI_CODES:
            return {"outcome": "internal_error", "detail": err.strip()[-300:], "code": code}
        lines = _error_lines(err, code)
        if code == 0:
            if any("error" in ln.lower() for ln in lines):
                return {"outcome": "silently_wrong", "detail": f"exit 0 with an error: {lines}", "code": code}
            import re

            if re.search(r"\bnan\b", proc.stdout, re.IGNORECASE):
                return {"outcome": "silent_nan", "detail": "NaN on stdout", "code": code}
            where = _nan_in_outputs(Path(tmp))
            if where:
                return {"outcome": "silent_nan", "detail": f"NaN in {where}", "code": code}
            if _faults_in_outputs(Path(tmp)):
                return {"outcome": "silently_wrong", "detail": "a run with fault steps, exit 0", "code": code}
            return {"outcome": "ok", "code": code}
        if code in (3, 5):
            if lines:
                return {"outcome": "internal_error", "detail": f"exit {code} with error lines: {lines}", "code": code}
            return {"outcome": "ok", "code": code, "detail": "run stopped or faulted, reported"}
        if len(lines) != 1:
            return {"outcome": "internal_error", "detail": f"exit {code} with {len(lines)} lines: {err.strip()[:300]}",
                    "code": code}  # fmt: skip
        note = "usage block" if code == 2 and err.lstrip().startswith("usage:") else ""
        return {"outcome": "clean_error", "code": code, "detail": lines[0][:200], "note": note}


# --- harness cases -----------------------------------------------------------------------------

HARNESS_POOLS = {
    "--controller": ["none", "pd", "exfast", "pd_ff", "pd_observer", "exfast_ff", "bogus", "", "exfast:horizon=0",
                     "pd:kp=[1]", "exfast:[[[", "pd:kp=nan", "exfast:horizon=2,delta_max=0.02", "pd:nosuch=1",
                     "pd:max_joint_velocity=0.001"],
    "--duration-s": ["0.01", "0.005", "0.02", "0", "-1", "nan", "inf", "x", "", "1e-9", "1e300", "0x10"],
    "--cycles": ["50", "200", "100", "0", "-1", "x", "1e3", "99999999999999999999", "100000000000"],
    "--period-us": ["100", "50", "1000", "9", "1000001", "-5", "x", "100.5"],
    "--priority": ["0", "0", "0", "-1", "100", "x"],
    "--cpu": ["0", "1", "0", "-1", "1024", "x"],
    "--cpu-dma-latency": ["-1", "0", "10", "1000001", "x"],
    "--policy-overrun": ["skip", "catchup", "skip", "x", ""],
    "--ignore-first": ["0", "5", "10", "-1", "1000000", "x"],
    "--halt-after-misses": ["0", "1", "5", "-1", "x"],
    "--on-fault": ["continue", "halt", "continue", "x"],
    "--json": ["@json", "@link", "@device", "@fifo", "", "@root", "@missing", "@csv"],
    "--dump": ["@csv", "@npy", "@link", "@txt", "", "@json", "@device"],
    "--inject-nan-at-s": ["0.005", "0", "0.002", "-1", "100", "x"],
    "--inject-spike-at-s": ["0.005", "0", "0.002", "-1", "x"],
    "--spike-value": ["0.5", "0.1", "-0.5", "nan", "1e308", "x"],
    "--inject-overrun-at-cycle": ["3", "0", "10", "-1", "100000", "x"],
    "--overrun-us": ["300", "100", "50", "0", "1e7", "x"],
    "--inject-joint": ["0", "3", "1", "4", "-1", "x"],
    "--seed": ["1", "2", "0", "-1", "x"],
    "--payload": ["0.1", "0", "0.5", "-1", "101", "nan", "x"],
    "--histogram-us": ["400", "100", "1000", "0", "1000001", "x"],
    "--config": ["@toml", "@toml", "@toml", "@file", "@missing", "@root", "@device", "@badtoml", "@deep"],
    "--algorithm": ["LD_SLSQP", "LD_SLSQP", "LD_SLSQP", "bogus"],
    "--horizon": ["1", "2", "1", "0", "x", "1000000"],
    "--time-budget-us": ["0", "10", "50", "-1", "nan", "x"],
}  # fmt: skip
HARNESS_FLAGS = ["--dry-run", "--help", "--bogus", "x", "--", "--quiet=1", "--require-rt"]


def harness_case(rng: random.Random) -> list[str]:
    options: list[str] = []
    for _ in range(rng.randint(0, 5)):
        if rng.random() < 0.1:
            options.append(rng.choice(HARNESS_FLAGS))
            continue
        name = rng.choice(sorted(HARNESS_POOLS))
        value = rng.choice(HARNESS_POOLS[name][:3] if rng.random() < 0.75 else HARNESS_POOLS[name])
        options += [f"{name}={value}"] if rng.random() < 0.15 else [name, value]
    base = ["--priority", "0", "--json", "@json"] + ([] if any("--cycles" in o for o in options) else ["--duration-s", "0.01"])
    return base + options


def _last_value(argv: list[str], name: str) -> str | None:
    value = None
    for i, a in enumerate(argv):
        if a == name and i + 1 < len(argv):
            value = argv[i + 1]
        elif a.startswith(name + "="):
            value = a.split("=", 1)[1]
    return value


def run_harness_case(argv: list[str], timeout: float, binary: str) -> dict:
    with tempfile.TemporaryDirectory(prefix="audit-harness-") as tmp:
        real, proc, ended = _run_among_specials(binary, argv, timeout, tmp)
        if ended is not None:
            return ended
        code, err = proc.returncode, proc.stderr
        if code not in HARNESS_CODES:
            return {"outcome": "internal_error", "detail": err.strip()[-300:], "code": code}
        helped = any(a in ("--help", "-h") for a in real)
        if code in (0, 4) and not helped:
            if "--dry-run" in real:
                try:
                    if _has_nan_json(proc.stdout):
                        return {"outcome": "silent_nan", "detail": "NaN in --dry-run's JSON", "code": code}
                except ValueError:
                    return {"outcome": "silently_wrong", "detail": "--dry-run's output is not JSON", "code": code}
                return {"outcome": "ok", "code": code}
            path = _last_value(real, "--json")
            p = Path(path) if path else None
            if p is not None and p.is_symlink():
                p = Path(os.path.realpath(p))
            if p is not None and p.is_file():
                try:
                    text = p.read_text()
                    if _has_nan_json(text):
                        return {"outcome": "silent_nan", "detail": f"NaN in the report {path}", "code": code}
                    report = json.loads(text)
                except ValueError as e:
                    return {"outcome": "silently_wrong", "detail": f"report not JSON: {e}", "code": code}
                # A fault is reported when the report's faults section counts it (the summary then
                # says so; --on-fault continue keeps the loop running and exits 0, as documented);
                # it is silent when the counts disagree, or a torque sent was not finite.
                faults = report.get("controller_stats", {}).get("status_counts", {}).get("fault", 0)
                section = report.get("faults") if isinstance(report.get("faults"), dict) else {}
                if faults and section.get("fault_cycles") != faults:
                    return {"outcome": "silently_wrong", "detail": f"{faults} fault steps, the report's faults "
                            f"section says {section.get('fault_cycles')}", "code": code}  # fmt: skip
                if section and section.get("torques_finite") is False:
                    return {"outcome": "silently_wrong", "detail": "a non-finite torque sent", "code": code}
            if code == 0 and any("error" in ln.lower() for ln in err.splitlines()):
                return {"outcome": "silently_wrong", "detail": f"exit 0 with an error: {err.strip()[:200]}", "code": code}
            return {"outcome": "ok", "code": code}
        if code == 0:
            return {"outcome": "ok", "code": code}
        lines = [ln for ln in err.splitlines() if ln.strip()]
        if len(lines) != 1:
            return {"outcome": "internal_error", "detail": f"exit {code} with {len(lines)} lines: {err.strip()[:300]}",
                    "code": code}  # fmt: skip
        return {"outcome": "clean_error", "code": code, "detail": lines[0][:200]}


# --- API cases (run in the worker) -------------------------------------------------------------

MAGNITUDES = [0.0, 1e-300, 1e-3, 0.1, 1.0, 1e3, 1e150, 1e300, -1e300, math.nan, math.inf, -math.inf]


class Wrong(Exception):
    """A result that is silently wrong (the message says why)."""


class NaNResult(Exception):
    """A non-finite number in a result that reports success."""


def _vector(rng: random.Random):
    import numpy as np

    # A valid vector about half the time: shape (4,) 4 times in 5, float64 3 times in 4, a bad
    # element 1 time in 4; else a wrong shape, dtype or magnitude.
    shape = (4,) if rng.random() < 0.8 else rng.choice([(), (1,), (3,), (5,), (4, 1), (2, 4), (0,)])
    dtype = np.float64 if rng.random() < 0.75 else rng.choice([np.float32, np.int64, np.complex128, np.bool_, "U4", object])
    base = np.array([0.0, 0.0, -0.6, 0.0])
    if shape == (4,):
        v = base + np.array([rng.uniform(-0.05, 0.05) for _ in range(4)])
        if rng.random() < 0.25:
            v[rng.randrange(4)] = rng.choice(MAGNITUDES)
    else:
        v = np.full(shape, rng.choice(MAGNITUDES[:6]))
    try:
        return np.asarray(v).astype(dtype)
    except (ValueError, OverflowError):
        return np.asarray(v)


def _finite_input(*arrays) -> bool:
    import numpy as np

    for a in arrays:
        a = np.asarray(a)
        if a.dtype.kind not in "fiu" or a.shape != (4,) or not np.isfinite(a.astype(float)).all():
            return False
    return True


def _check_numbers(result, what: str) -> None:
    import numpy as np

    values = result.values() if isinstance(result, dict) else [result]
    for v in values:
        if isinstance(v, (int, float, np.ndarray, list, tuple)) and not isinstance(v, bool):
            try:
                a = np.asarray(v, dtype=float)
            except (TypeError, ValueError):
                continue
            if not np.isfinite(a).all():
                raise NaNResult(f"{what}: non-finite {a!r}"[:200])


def _message_ok(e: BaseException, names: tuple[str, ...]) -> bool:
    """Whether the message names one of the arguments (or the call: pybind11's signature list)."""
    text = str(e).strip()
    head = text.split("\n")[0][:120]
    return bool(text) and ("" in names or "incompatible function arguments" in head
                           or any(n and (n in head) for n in names))


SCALARS = [0.5, 1.0, 100.0, 0.0, -1.0, 1e308, -1e308, 1e-300, math.nan, math.inf, -math.inf, True, "1.0", "x", [1.0],
           (1.0,), None, 1j, 10**400, [1.0, 2.0, 3.0, 4.0], {"a": 1}]


def _scalar_bad(value) -> bool:
    """A value no scalar setting may take (a type error), whatever its range."""
    import numpy as np

    if isinstance(value, (bool, str, complex, list, tuple, dict)) or value is None:
        return True
    if isinstance(value, int) and abs(value) > 1e308:
        return True
    return isinstance(value, float) and math.isnan(value) or isinstance(value, np.ndarray)


def api_case(rng: random.Random):
    """(label, callable): the callable returns a description of the outcome or raises Wrong /
    NaNResult / the exception of the call (ValueError/TypeError: a clean error)."""
    import numpy as np

    import veloce_rt as vr
    from veloce_rt import atomic, config, harness

    family = rng.choices(
        ["model1", "model2", "dynamics", "fk", "settings", "controller", "step", "simulate", "sample", "config",
         "atomic", "harness_args", "trajectory", "extras"],
        weights=[12, 10, 6, 5, 20, 8, 8, 8, 5, 8, 4, 4, 2, 3],
    )[0]  # fmt: skip
    model = vr.Veloce()
    if family == "model1":
        fn = rng.choice(["inverse_kinematics", "jacobian", "joint_mass_matrix", "joint_gravity", "potential_energy",
                         "forward_kinematics"])  # fmt: skip
        x = _vector(rng)

        def call():
            r = getattr(model, fn)(x)
            if not _finite_input(x):
                raise Wrong(f"{fn} accepted {x!r}")
            _check_numbers(r if not isinstance(r, tuple) else r[0], fn)
            return "ok"

        return f"Veloce.{fn}({x!r:.60})", call, ("X", "q")
    if family == "model2":
        fn = rng.choice(["jdot_xdot", "cartesian_velocity", "joint_velocity", "joint_coriolis", "energy"])
        v = _vector(rng)
        X = model.home_pose()

        def call():
            r = getattr(model, fn)(X, v)
            if not _finite_input(v):
                raise Wrong(f"{fn} accepted {v!r}")
            _check_numbers(r, fn)
            return "ok"

        return f"Veloce.{fn}(home, {v!r:.60})", call, ("Xd", "qd", "X", "q")
    if family == "dynamics":
        X, Xd, Xdd = (_vector(rng) if rng.random() < 0.4 else np.array([0.0, 0.0, -0.6, 0.0]) for _ in range(3))

        def call():
            r = model.inverse_dynamics(X, Xd, Xdd)
            if not _finite_input(X, Xd, Xdd):
                raise Wrong("inverse_dynamics accepted a bad argument")
            _check_numbers(r, "inverse_dynamics")
            return "ok"

        return "Veloce.inverse_dynamics", call, ("X", "Xd", "Xdd")
    if family == "fk":
        q = model.inverse_kinematics(model.home_pose()) if rng.random() < 0.5 else _vector(rng)
        guess = None if rng.random() < 0.3 else _vector(rng)

        def call():
            r = model.forward_kinematics(q, guess)
            if not _finite_input(q) or (guess is not None and not _finite_input(guess)):
                raise Wrong("forward_kinematics accepted a bad argument")
            _check_numbers(r, "forward_kinematics")
            return "ok"

        return "Veloce.forward_kinematics", call, ("q", "guess")
    if family in ("settings", "controller"):
        cls = rng.choice([vr.PdSettings, vr.ExFastSettings, vr.PlantOptions, vr.VeloceParams] if family == "settings"
                         else [vr.PD, vr.ExFastNmpcPd, vr.PDFeedforward])  # fmt: skip
        settings_of = {vr.PD: vr.PdSettings, vr.ExFastNmpcPd: vr.ExFastSettings, vr.PDFeedforward: vr.PdFeedforwardSettings}
        names = cls.field_names if hasattr(cls, "field_names") else settings_of[cls].field_names
        name = rng.choice(names)
        value = rng.choice(SCALARS)
        default = None
        with contextlib.suppress(Exception):
            made = cls()
            default = (made.settings if hasattr(made, "settings") else made).to_dict().get(name)
        if rng.random() < 0.5 and default is not None:  # a plausible value: the default scaled or flipped
            if isinstance(default, bool):
                value = not default
            elif isinstance(default, (int, float)) and not isinstance(default, bool) and math.isfinite(default):
                value = type(default)(default * rng.choice([0.5, 1.0, 2.0, 1.5]) or rng.choice([1, 2]))
            elif isinstance(default, (list, tuple)) or hasattr(default, "shape"):
                value = [v * rng.choice([0.5, 1.0, 2.0]) for v in np.asarray(default, dtype=float).ravel().tolist()]
        elif rng.random() < 0.3:
            value = rng.choice([0.5, 1.0, 2.0, 10.0, 0.01]) * rng.choice([1, -1, 1e3, 1e-3])

        def call():
            try:
                obj = cls(**{name: value})
            except (ValueError, TypeError):
                raise
            current = None
            with contextlib.suppress(Exception):
                current = (obj.settings if hasattr(obj, "settings") else obj).to_dict().get(name)
            is_vector_field = isinstance(current, (list, tuple)) or (hasattr(current, "shape") and np.ndim(current) > 0)
            kind_ok = isinstance(current, bool) and isinstance(value, bool) or isinstance(current, str) and isinstance(value, str)
            if not kind_ok and not is_vector_field and _scalar_bad(value) and not (value is None and current is None):
                if not (isinstance(current, bool) and value in (0, 1)):
                    raise Wrong(f"{cls.__name__}({name}={value!r}) accepted")
            return _exercise(vr, cls, obj)

        # The run of an accepted object may blame the robot's parameters or the trajectory.
        return f"{cls.__name__}({name}={value!r:.40})", call, (name, "params", "trajectory", "plant") + tuple(names)
    if family == "step":
        c = rng.choice([vr.PD, vr.ExFastNmpcPd])()
        home_q = vr.Veloce().inverse_kinematics(vr.paper_scenario().sample(0.0)["X"])
        q = home_q + rng.uniform(-0.01, 0.01) if rng.random() < 0.6 else _vector(rng)
        qd = np.zeros(4) + rng.uniform(-0.1, 0.1) if rng.random() < 0.6 else _vector(rng)
        t = rng.choice([0.0, 0.1, 1.0, 5.0, -1.0, 1e300]) if rng.random() < 0.7 else rng.choice([math.nan, math.inf, "x", True, None])
        traj = vr.paper_scenario()

        def call():
            tau, info = c.step(q, qd, traj, t)
            if not (_finite_input(q, qd) or info.get("status") == "fault"):
                raise Wrong(f"step accepted non-finite input without a fault: {info}")
            if not isinstance(t, float) or isinstance(t, bool):
                raise Wrong(f"step accepted t={t!r}")
            _check_numbers(np.asarray(tau), "step torque")
            return "ok"

        return "Controller.step", call, ("q", "qd", "t")
    if family == "simulate":
        # Each argument valid 3 times in 4 (then the run itself is audited), else a bad one.
        duration = rng.choice([0.02, 0.05, 0.01]) if rng.random() < 0.75 else rng.choice([0.0, -1.0, math.nan, math.inf, "0.1", True])
        log_every = rng.choice([1, 5, 3]) if rng.random() < 0.75 else rng.choice([0, -1, 1.5, True, "2"])
        plant_kw = rng.choice([{}, {"payload_mass": 0.2}, {"encoder_counts_per_rev": 0}, {"one_period_delay": True},
                               {"coulomb_friction": 0.1}, {"following_error_limit": 1e-9}, {"structural_mode_hz": 80.0}])
        if rng.random() < 0.25:
            plant_kw = rng.choice([{"velocity_filter_hz": 1e308}, {"period": 1e-9}, {"payload_mass": 1e308},
                                   {"torque_bandwidth_hz": 1e308}, {"payload_mass": [0.1]}, {"substeps": 0}])  # fmt: skip
        controller = rng.choice(["pd", "exfast", "pd_slow", "exfast_slow"])
        traj = vr.paper_scenario()

        def call():
            plant = vr.Plant(options=vr.PlantOptions(**plant_kw)) if plant_kw else None
            c = {"pd": vr.PD, "exfast": vr.ExFastNmpcPd}.get(controller.split("_")[0])
            c = c(max_joint_velocity=0.001) if controller.endswith("slow") else c()
            d = duration if duration is not None else 0.02
            r = vr.simulate(c, traj, plant, duration=d, log_every=log_every)
            if not isinstance(d, (int, float)) or isinstance(d, bool) or not (0 < d < math.inf):
                raise Wrong(f"simulate accepted duration={d!r}")
            return _check_run(r)

        return f"simulate({controller}, plant={plant_kw}, duration={duration!r}, log_every={log_every!r})", call, \
            ("duration", "log_every", "plant") + tuple(vr.PlantOptions.field_names)
    if family == "sample":
        t = rng.choice([0.0, 1.0, 12.9, 100.0, -1.0, math.nan, math.inf, "x", True, None, [0.1], 1j, np.float32(0.5)])
        traj = rng.choice([vr.paper_scenario, lambda: vr.pick_and_place(0.5), vr.contour_scenario])()

        def call():
            s = traj.sample(t)
            if isinstance(t, (bool, str, list, complex)) or t is None or not math.isfinite(float(t)):
                raise Wrong(f"sample accepted t={t!r}")
            _check_numbers(s, "sample")
            return "ok"

        return f"sample({t!r})", call, ("t",)
    if family == "trajectory":
        args = rng.choice([(0.5,), (0.0,), (-1.0,), (math.nan,), ("x",), (True,), ([0.5],), (1e308,)])

        def call():
            traj = vr.pick_and_place(*args)
            _check_numbers(traj.sample(0.1), "pick_and_place")
            if not (isinstance(args[0], float) and 0 < args[0] < 1e6):
                raise Wrong(f"pick_and_place accepted {args!r}")
            return "ok"

        return f"pick_and_place{args!r}", call, ("move_time",)
    if family == "extras":  # peak_acceleration_g, Plant.step and simulate's metric settings
        which = rng.choice(["peak", "plant_step", "metrics"])
        value = rng.choice([1e-3, 1e-2, 0.5, 2.0, 0.0, -1.0, 1e308, math.nan, math.inf, True, "0.1", [1e-3], None])
        torque = rng.choice([np.zeros(4), np.ones(4), np.full(4, 1e308), np.full(4, math.nan), np.zeros(3), [True] * 4])
        key = rng.choice(["saturation_torque", "motor_constant"])

        def call():
            if which == "peak":
                r = vr.peak_acceleration_g(vr.paper_scenario(), value)
                if _scalar_bad(value) or not (isinstance(value, float) and 0 < value <= 13.0):
                    raise Wrong(f"peak_acceleration_g accepted step={value!r}, gave {r}")
                _check_numbers(r, "peak_acceleration_g")
            elif which == "plant_step":
                plant = vr.Plant()
                applied = plant.step(torque)
                if not _finite_input(torque):
                    raise Wrong(f"Plant.step accepted {torque!r}")
                _check_numbers(applied, "Plant.step")
                _check_numbers(plant.qd, "Plant.qd")
            else:
                r = vr.simulate(vr.PD(), vr.paper_scenario(), duration=0.01, **{key: value})
                # None: the controller's torque limit; inf: never saturated (the binding allows it).
                if key == "saturation_torque" and (value is None or value == math.inf):
                    return _check_run(r)
                if _scalar_bad(value) or not (isinstance(value, float) and 0 < value < math.inf):
                    raise Wrong(f"simulate accepted a metric setting {value!r}")
                return _check_run(r)
            return "ok"

        return f"{which}({value!r:.30}, {np.asarray(torque).tolist()!r:.40})", call, ("step", "tau", "saturation_torque",
                                                                                       "motor_constant")
    if family == "config":
        fn = rng.choice(["parse_controller", "parse_assignments", "parse_waypoints", "load_toml", "parse_axis",
                         "plant_from_table", "scenario_from_table"])  # fmt: skip
        pool = {
            "parse_controller": [None, 5, "", "pd", "bogus", "pd:kp=[[[" + "[" * 3000, "pd:kp=1,kp=2", "pd:kp=[1.0]",
                                 "exfast:horizon=x", ["pd"], "pd:label='a'", "pd:=1"],
            "parse_assignments": [None, ["kp=1"], ["kp"], "kp=1", [5], ["=1"], [""], ["a.b.c=1"]],
            "parse_waypoints": [None, "", "0,0,-580,0; 0,0,-600,0", "1,2,3", "a", "nan,0,-580,0;0,0,-600,0", 5, ";;"],
            "load_toml": ["@toml", "@badtoml", "@deep", "@missing", "@device", "@root", None, 5],
            "parse_axis": [None, "", "plant.payload_mass=0,1", "bogus", "plant.payload_mass=0:1:0",
                           "plant.payload_mass=uniform(1,0)", "plant.payload_mass=normal(0,-1)", 5, "x=choice()"],
            "plant_from_table": [None, {}, {"payload_mass": 0.1}, {"payload_mass": "x"}, {"nosuch": 1}, {"period": 0},
                                 {"robot": 5}, {"payload_mass": [0.1]}, "x"],
            "scenario_from_table": [None, {}, {"preset": "short"}, {"preset": "bogus"}, {"preset": "paper", "waypoints_mm_deg": [[0, 0, -580, 0]]},
                                    {"move_time": -1}, {"waypoints_mm_deg": []}, {"duration": "x"}, 5],
        }[fn]  # fmt: skip
        arg = rng.choice(pool)

        def call():
            if fn == "parse_axis":
                from veloce_rt import sweep

                r = sweep.parse_axis(arg)
            elif fn == "parse_assignments":
                r = config.parse_assignments(arg, "--set")
            elif fn == "parse_waypoints":
                r = config.parse_waypoints(arg, "--waypoints")
            elif fn == "load_toml":
                with tempfile.TemporaryDirectory() as tmp:
                    sp = Specials(Path(tmp))
                    _prepare_tomls(sp)
                    try:
                        r = config.load_toml(sp.path(arg) if isinstance(arg, str) else arg)
                    finally:
                        sp.close()
            else:
                r = getattr(config, fn)(arg)
            return f"ok {type(r).__name__}"

        return f"config.{fn}({arg!r:.60})", call, ("",)
    if family == "atomic":
        target = rng.choice(["@out", "@device", "@fifo", "@link", "@file", "@root", "@missing", "@sub"])
        fn = rng.choice(["write_text", "write_json"])

        def call():
            with tempfile.TemporaryDirectory() as tmp:
                sp = Specials(Path(tmp))
                try:
                    p = sp.path(target)
                    if fn == "write_text":
                        atomic.write_text(p, "hello\n")
                    else:
                        atomic.write_json(p, {"a": 1})
                    gone = sp.destroyed()
                finally:
                    sp.close()
                if gone:
                    raise DestroyedFile(f"{fn}({target}) replaced {gone}")
            return "ok"

        return f"atomic.{fn}({target})", call, ("",)
    # harness_args: build_args only (no process)
    kw = rng.choice([{"duration_s": 0.05, "cycles": 10}, {"period_us": "100"}, {"priority": 1.5}, {"extra_args": "x"},
                     {"settings": "horizon=5"}, {"controller": None}, {"require_rt": 1}, {"cycles": 10},
                     {"settings": {"horizon": 5}}, {"controller": "exfast:horizon=5", "settings": {"kp": [1, 2, 3, 4]}},
                     {"duration_s": math.nan}, {"settings": {"kp": None}}])  # fmt: skip

    def call():
        args = harness.build_args(**kw)
        if "duration_s" in kw and "cycles" in kw:
            raise Wrong("build_args dropped one of duration_s and cycles")
        return f"ok {len(args)} args"

    return f"harness.build_args({kw!r:.60})", call, tuple(kw) + ("",)


class DestroyedFile(Exception):
    pass


def _check_run(r) -> str:
    import numpy as np

    stats = r.step_statistics()
    fault_steps = stats.get("status_counts", {}).get("FAULT", 0) + stats.get("status_counts", {}).get("fault", 0)
    if fault_steps and not r.faulted:
        raise Wrong(f"{fault_steps} steps in FAULT, SimResult.faulted False")
    if r.error or r.faulted or r.tripped:
        return "ok (stopped/faulted/tripped, reported)"
    for name in ("X_error", "q_error", "tau"):
        if not np.isfinite(np.asarray(getattr(r, name), dtype=float)).all():
            raise NaNResult(f"{name} non-finite in a run that reports success")
    m = r.metrics()
    _check_numbers({k: v for k, v in m.items() if isinstance(v, (int, float))}, "metrics")
    return "ok"


def _exercise(vr, cls, obj) -> str:
    """An accepted settings object in a short closed-loop run: finite, or a reported failure."""
    traj = vr.paper_scenario()
    if cls in (vr.PdSettings,):
        c, plant = vr.PD(obj), None
    elif cls in (vr.ExFastSettings,):
        c, plant = vr.ExFastNmpcPd(obj), None
    elif cls is vr.PlantOptions:
        c, plant = vr.PD(), vr.Plant(options=obj)
    elif cls is vr.VeloceParams:
        c, plant = vr.PD(), vr.Plant(params=obj)
    else:
        c, plant = obj, None
    r = vr.simulate(c, traj, plant, duration=0.01)
    return _check_run(r)


def worker(seed: int) -> None:
    """Reads case numbers on stdin, writes one JSON line per case on stdout."""
    import warnings

    warnings.simplefilter("ignore")
    for line in sys.stdin:
        i = int(line)
        rng = random.Random(f"api-{seed}-{i}")
        try:
            label, call, names = api_case(rng)
        except Exception as e:  # the case could not be built: an error of the API used to build it
            print(json.dumps({"i": i, "outcome": "internal_error", "label": "case", "detail": repr(e)[:300]}), flush=True)
            continue
        note = ""
        try:
            with open(os.devnull, "w") as devnull, contextlib.redirect_stdout(devnull):
                detail = call()
            outcome = "ok"
        except Wrong as e:
            outcome, detail = "silently_wrong", str(e)
        except NaNResult as e:
            outcome, detail = "silent_nan", str(e)
        except DestroyedFile as e:
            outcome, detail = "destroyed_file", str(e)
        except (ValueError, TypeError) as e:
            text = str(e)
            outcome = "clean_error" if text.strip() else "internal_error"
            detail = f"{type(e).__name__}: {text[:200]}"
            if outcome == "clean_error" and not _message_ok(e, names):
                note = "a message that does not start with the argument's name"
        except OSError as e:  # an output the OS refused (a directory, a missing folder): documented as OSError
            outcome, detail = ("clean_error", f"{type(e).__name__}: {e}"[:200]) if e.errno else ("internal_error", repr(e)[:200])
        except Exception as e:
            outcome, detail = "internal_error", f"{type(e).__name__}: {e}"[:300]
        row = {"i": i, "outcome": outcome, "label": label[:160], "detail": str(detail)[:300]}
        print(json.dumps({**row, "note": note} if note else row), flush=True)


def run_api(n: int, seed: int, timeout: float) -> list[dict]:
    results: list[dict] = []
    i = 0
    while i < n:
        proc = subprocess.Popen([sys.executable, __file__, "--worker", "--seed", str(seed)], stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, bufsize=1)  # fmt: skip
        assert proc.stdin and proc.stdout
        first = True
        while i < n:
            proc.stdin.write(f"{i}\n")
            proc.stdin.flush()
            ready, _, _ = select.select([proc.stdout], [], [], timeout + (30 if first else 0))
            first = False
            if not ready:
                proc.kill()
                proc.wait()
                results.append({"i": i, "outcome": "hang", "detail": f"no answer within {timeout:g} s"})
                i += 1
                break
            line = proc.stdout.readline()
            if not line:
                code = proc.wait()
                results.append({"i": i, "outcome": "crash" if code < 0 else "internal_error",
                                "detail": f"worker exited {code}"})  # fmt: skip
                i += 1
                break
            results.append(json.loads(line))
            i += 1
        else:
            proc.stdin.close()
            proc.wait()
    return results


def _find_script() -> str:
    exe = Path(sys.executable).with_name("veloce-rt")
    return str(exe) if exe.exists() else (shutil.which("veloce-rt") or "veloce-rt")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--api", type=int, default=4000, help="API calls (default 4000)")
    p.add_argument("--cli", type=int, default=200, help="veloce-rt invocations (default 200)")
    p.add_argument("--harness", type=int, default=150, help="veloce-rt-harness invocations (default 150)")
    p.add_argument("--timeout", type=float, default=60.0, help="seconds per case (default 60)")
    p.add_argument("--json", default=None, help="write every case and its outcome here")
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.worker:
        worker(args.seed)
        return 0
    import veloce_rt
    from veloce_rt import harness

    start = time.time()
    families: dict[str, list[dict]] = {}
    print(f"audit: veloce_rt {veloce_rt.__version__} at {veloce_rt.__file__}; seed {args.seed}", flush=True)
    families["api"] = run_api(args.api, args.seed, args.timeout)
    print(f"audit: {args.api} API calls in {time.time() - start:.0f} s", flush=True)
    script = _find_script()
    cli_results = []
    rng = random.Random(f"cli-{args.seed}")
    for i in range(args.cli):
        argv_i = cli_case(rng)
        r = run_cli_case(argv_i, args.timeout, script)
        cli_results.append({"i": i, "label": " ".join(argv_i)[:200], **r})
    families["cli"] = cli_results
    print(f"audit: {args.cli} CLI cases in {time.time() - start:.0f} s", flush=True)
    binary = str(harness.find_binary())
    h_results = []
    rng = random.Random(f"harness-{args.seed}")
    for i in range(args.harness):
        argv_i = harness_case(rng)
        r = run_harness_case(argv_i, args.timeout, binary)
        h_results.append({"i": i, "label": " ".join(argv_i)[:200], **r})
    families["harness"] = h_results
    elapsed = time.time() - start

    print(f"\naudit: {sum(len(v) for v in families.values())} cases in {elapsed:.0f} s (seed {args.seed})")
    header = f"{'family':<9}" + "".join(f"{c:>16}" for c in CLASSES) + f"{'total':>8}"
    print(header)
    totals: Counter = Counter()
    for fam, rows in families.items():
        counts = Counter(r["outcome"] for r in rows)
        totals.update(counts)
        print(f"{fam:<9}" + "".join(f"{counts.get(c, 0):>16}" for c in CLASSES) + f"{len(rows):>8}")
    print(f"{'all':<9}" + "".join(f"{totals.get(c, 0):>16}" for c in CLASSES) + f"{sum(totals.values()):>8}")
    notes = Counter(r.get("note") for rows in families.values() for r in rows if r.get("note"))
    for note, count in notes.items():
        print(f"note: {count} clean errors with {note}")
    bad = [(fam, r) for fam, rows in families.items() for r in rows if r["outcome"] in BAD_CLASSES]
    for fam, r in bad[:100]:
        print(f"  {r['outcome']}: {fam} #{r['i']}: {r.get('label', '')} -> {r.get('detail', '')}")
    if args.json:
        Path(args.json).write_text(json.dumps({"seed": args.seed, "elapsed_s": elapsed, "families": families}, indent=1))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
