"""What machine a result came from: recorded in every manifest, in timing.json and bench.json,
so that a timing can be read against the hardware and the load it was measured under."""

from __future__ import annotations

import os
import platform
import subprocess
from pathlib import Path
from typing import Any

import numpy as np

from . import _core


def git_commit() -> str:
    """The short commit of the checkout this package runs from; "" for an installed copy."""
    try:
        r = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=Path(__file__).resolve().parent,
                           capture_output=True, text=True, timeout=5)  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return ""
    return r.stdout.strip() if r.returncode == 0 else ""


def cpu_model() -> str:
    """The CPU's model name (/proc/cpuinfo), or what the platform module says."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_info() -> dict[str, Any]:
    """CPU, cores, platform, the Python, numpy and veloce-rt versions, the load average now
    and the source commit (when run from a checkout)."""
    info: dict[str, Any] = {
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "veloce_rt": _core.__version__,
    }
    try:
        info["load_average"] = list(os.getloadavg())
    except OSError:
        pass
    commit = git_commit()
    if commit:
        info["git_commit"] = commit
    return info
