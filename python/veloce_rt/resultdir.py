"""A result directory: what every command with ``--out`` writes into, and when it is complete.

A directory is complete once its ``manifest.json`` exists: ``prepare_out_dir`` removes a stale
manifest (and an INCOMPLETE marker) before a command writes anything, every file goes through
``veloce_rt.atomic``, and ``write_manifest`` comes last. A failure or a Ctrl-C in between
leaves an ``INCOMPLETE`` file saying why (``write_or_mark``), and ``check_complete`` (what
``veloce-rt plot`` and the report call) refuses such a directory with a one-line ValueError.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, Callable, TypeVar

from . import atomic
from .jsonable import plain
from .runs import RunLog

#: Name of the marker file of an interrupted or failed run's directory.
INCOMPLETE = "INCOMPLETE"

T = TypeVar("T")


def prepare_out_dir(out_dir: Any, option: str = "--out") -> Path:
    """The output directory, created, checked writable (``atomic.ensure_out_dir``: ValueError
    for an empty path, ``atomic.OutputPathError`` for one that cannot be written), and marked as
    not yet complete: a stale manifest.json of an earlier run is removed (the new one is written
    last) and so is an earlier INCOMPLETE marker."""
    out = atomic.ensure_out_dir(out_dir, option)
    for stale in ("manifest.json", INCOMPLETE):
        try:
            (out / stale).unlink()
        except FileNotFoundError:
            pass
    return out


def mark_incomplete(out_dir: Path, reason: str) -> None:
    """Leaves an INCOMPLETE file saying why (plot and report refuse the directory); quiet when
    even that cannot be written (a full disk)."""
    try:
        atomic.write_text(Path(out_dir) / INCOMPLETE, f"This directory is incomplete: {reason}\nRun the command again.\n")
    except OSError:
        pass


def write_or_mark(out: Path, body: Callable[[], T]) -> T:
    """Runs body; on any failure (Ctrl-C included) marks the directory INCOMPLETE and re-raises."""
    try:
        return body()
    except BaseException as e:
        what = "interrupted (Ctrl-C)" if isinstance(e, KeyboardInterrupt) else f"{type(e).__name__}: {e}"
        mark_incomplete(out, " ".join(what.split()))
        raise


def write_manifest(out_dir: Path, manifest: Mapping[str, Any]) -> None:
    """Writes manifest.json atomically: the last file of a result directory, whose presence
    says the directory is complete."""
    atomic.write_json(Path(out_dir) / "manifest.json", plain(manifest))


def read_manifest(out_dir: Path) -> dict[str, Any]:
    p = out_dir / "manifest.json"
    if not p.exists():
        return {}
    try:
        return json.loads(p.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ValueError(f"{p}: not valid JSON ({e}); the directory is corrupted: run the command again") from None


def check_complete(out_dir: Any, command: str = "plot") -> dict[str, Any]:
    """The manifest of a complete result directory, or ValueError (one line) saying why the
    directory is not one: missing, interrupted (INCOMPLETE or no manifest.json), corrupted
    manifest, or a listed log missing."""
    out = Path(out_dir)
    if not out.is_dir():
        raise ValueError(f"{command}: {out} is not a directory")
    marker = out / INCOMPLETE
    if marker.exists():
        first = marker.read_text(errors="replace").strip().splitlines()
        raise ValueError(f"{command}: {out} is incomplete ({first[0] if first else 'INCOMPLETE'}); run the command again")
    if not (out / "manifest.json").exists():
        raise ValueError(
            f"{command}: {out} has no manifest.json: not a result directory, or its run was interrupted; run the command again"
        )
    manifest = read_manifest(out)
    if not isinstance(manifest, dict):
        raise ValueError(f"{command}: {out}/manifest.json is not a manifest; the directory is corrupted: run the command again")
    for f in listed_logs(out, manifest, command):
        if not f.is_file():
            raise ValueError(f"{command}: {out} is missing {f.relative_to(out.resolve())} (listed in manifest.json); run the command again")
    return manifest


def _corrupted(command: str, out: Path, what: str) -> ValueError:
    return ValueError(f"{command}: {out}/manifest.json {what}; the directory is corrupted: run the command again")


def listed_logs(out: Path, manifest: Mapping[str, Any], command: str = "plot") -> list[Path]:
    """The files of the manifest's ``runs``, resolved; ValueError when an entry is not a run, or
    its file lies outside the result directory (``/etc/passwd``, ``../../x.npz``, a symlink out):
    a manifest is data, and plot reads only the directory it was given."""
    runs = manifest.get("runs", [])
    if not isinstance(runs, list):
        raise _corrupted(command, out, f"has runs of type {type(runs).__name__}, not a list")
    root = out.resolve()
    files = []
    for r in runs:
        if not isinstance(r, dict) or not isinstance(r.get("file", ""), str):
            raise _corrupted(command, out, f"lists a run that is not a {{name, file}} object: {r!r:.80}")
        if "file" not in r:
            continue
        f = (root / r["file"]).resolve()
        if f == root or root not in f.parents:
            raise _corrupted(command, out, f"lists the log {r['file']!r:.80}, outside the result directory")
        files.append(f)
    return files


def load_logs(out_dir: Path, names: Iterable[str] | None = None) -> list[RunLog]:
    """The logs of a result directory: the named ones (from the manifest) or every logs/*.npz."""
    if names is not None:
        return [RunLog.load(out_dir / "logs" / f"{n}.npz") for n in names]
    return [RunLog.load(p) for p in sorted((out_dir / "logs").glob("*.npz"))]
