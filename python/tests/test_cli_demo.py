"""The veloce-rt command line and the demo it runs."""

from __future__ import annotations

import subprocess
import sys

import pytest

import veloce_rt
from veloce_rt import cli, demo


def test_demo_prints_the_model_at_home_and_a_plant_run(capsys):
    assert cli.main(["demo", "--duration", "0.003", "--print-every", "0.001"]) == 0
    out = capsys.readouterr().out
    for expected in ("pose X", "joint angles q", "inverse Jacobian J_m", "gravity torque", "joint mass matrix", "plant:"):
        assert expected in out
    assert "-0.6245" in out and "-0.68449" in out
    assert len([line for line in out.splitlines() if line.strip().startswith(("0.00", "1.00", "2.00", "3.00"))]) == 4


@pytest.mark.parametrize("argv", [[], ["nope"], ["demo", "--duration", "-1"], ["demo", "--duration", "x"], ["demo", "--bogus"]])
def test_bad_arguments_exit_non_zero_with_a_message(argv, capsys):
    try:
        code = cli.main(argv)
    except SystemExit as e:
        code = e.code
    assert code != 0
    assert "error" in capsys.readouterr().err


def test_version_flag(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["--version"])
    assert e.value.code == 0
    assert veloce_rt.__version__ in capsys.readouterr().out


def test_the_package_runs_as_the_command_line():
    """``python -m veloce_rt COMMAND`` is ``veloce-rt COMMAND``: same output, same exit code."""
    r = subprocess.run([sys.executable, "-m", "veloce_rt", "demo", "--duration", "0.001"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "gravity torque" in r.stdout
    bad = subprocess.run([sys.executable, "-m", "veloce_rt", "demo", "--bogus"], capture_output=True, text=True, timeout=120)
    assert bad.returncode == cli.EXIT_USAGE
    assert "veloce-rt demo: error: unrecognized arguments: --bogus" in bad.stderr


def test_demo_run_returns_zero():
    import io

    buf = io.StringIO()
    assert demo.run(duration=0.001, print_every=0.001, out=buf) == 0
    assert "plant:" in buf.getvalue()
