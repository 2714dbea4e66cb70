"""Atomic file output: every file veloce-rt writes goes through here.

A file is written to a temporary name in its own directory (``.<name>.<random>.tmp``),
flushed to disk and renamed over the final name, so a reader sees either the old file or the
complete new one, never a half-written one: a full disk, a read-only directory or a Ctrl-C
leaves the previous state (and no temporary file) behind.

- ``atomic_path(path)``: a context manager giving a temporary path to write with any library
  (``fig.savefig``, ``zipfile``); renamed on success, deleted on failure.
- ``write_text(path, text)``, ``write_bytes(path, data)``, ``write_json(path, obj)``.
- ``ensure_out_dir(path)`` and ``check_out_file(path)``: an output directory or file checked
  before a command computes anything (``OutputPathError``, the command line's exit 4, when it
  cannot be written: a file where a directory goes, a path below a file, ``/proc``, a
  read-only or full file system, no permission).

Only a regular file (or a new name) is replaced by a rename. A symlink is followed and its
target written atomically (the temporary file in the target's directory), so the link
survives, as editors do. A character device or a FIFO (``/dev/null``, ``/dev/stdout``, a pipe)
is written straight through: a rename would put a regular file in place of the device. Its
write errors (ENOSPC from ``/dev/full``) are raised as OSError naming the path, like a full
disk's. A block device or a socket is refused (OSError EINVAL).

A result directory is complete only once its ``manifest.json`` exists: the experiment writers
remove a stale manifest before they start and write the new one last (``resultdir.py``).
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import shutil
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _umask()


def out_dir_path(out_dir: Any, option: str = "--out") -> Path:
    """``out_dir`` as a Path; ValueError naming ``option`` for an empty one, which Path would
    read as the current directory (``--out ''`` writing a whole result set where the command
    was run)."""
    if out_dir is None or not os.fspath(out_dir).strip():
        raise ValueError(f"{option}: empty path; give a directory")
    return Path(out_dir)


class OutputPathError(OSError):
    """An output path that cannot be written, said whole in its message (the command line's exit
    4, as a write that fails: docs/experiments.md, "Exit codes")."""


def _probe(directory: Path, option: str, shown: Any) -> None:
    """A file created and removed in ``directory``: what a write will need (the permission, a
    writable file system with room for an inode), found out before the work, not after it."""
    try:
        fd, name = tempfile.mkstemp(prefix=".veloce-probe.", dir=directory)
        os.close(fd)
        os.unlink(name)
    except OSError as e:
        raise OutputPathError(f"{option} {shown}: cannot write in {directory} ({e.strerror or e}); choose another {option}") from None


def _make_dir(out: Path, option: str, shown: Any) -> None:
    """Creates ``out`` (and its parents) and probes it; OutputPathError naming ``option`` and the
    path given (``shown``) when it cannot be a writable directory."""
    for p in (out, *out.parents):
        if p.exists() and not p.is_dir():
            if p == Path(shown):
                raise OutputPathError(f"{option} {shown}: is a file, not a directory; remove it or choose another {option}")
            raise OutputPathError(f"{option} {shown}: {p} is a file, not a directory; choose another {option}")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputPathError(f"{option} {shown}: cannot create {out} ({e.strerror or e}); choose another {option}") from None
    _probe(out, option, shown)


def ensure_out_dir(out_dir: Any, option: str = "--out") -> Path:
    """The output directory ``out_dir``, created (with its parents) and checked writable by a
    probe file; ValueError naming ``option`` for an empty path, OutputPathError when it cannot
    be written: a file of that name, a path below a file, a place where no directory can be
    made (``/proc``), a read-only file system, no permission."""
    out = out_dir_path(out_dir, option)
    _make_dir(out, option, out)
    return out


def check_out_file(path: Any, option: str = "--out") -> Path:
    """The output file ``path``, checked before the work that fills it: ValueError naming
    ``option`` for an empty path, OutputPathError for a directory, a path below a file, or a
    directory it cannot be written in (tested by a probe file there; a missing parent is
    created, as the write would). A device or a FIFO is written straight through (no probe:
    opening a FIFO would wait for its reader)."""
    if path is None or not os.fspath(path).strip():
        raise ValueError(f"{option}: empty path; give a file name")
    final, direct = output_target(path)
    if direct:
        return Path(path)
    if final.is_dir():
        raise OutputPathError(f"{option} {path}: is a directory, not a file; choose a file name")
    _make_dir(final.parent, option, path)
    return Path(path)


def output_target(path: Any) -> tuple[Path, bool]:
    """(the file a write to ``path`` goes to, whether it is written straight through): a
    symlink's target (a dangling one's too, which the write creates), and True for a character
    device or a FIFO. Raises OSError for a symlink loop, a block device or a socket."""
    final = Path(path)
    if final.is_symlink():
        final = Path(os.path.realpath(final))
        if final.is_symlink():  # realpath gives up on a loop and returns a link
            raise OSError(errno.ELOOP, os.strerror(errno.ELOOP), os.fspath(path))
    try:
        mode = os.stat(final).st_mode
    except FileNotFoundError:
        return final, False
    if stat.S_ISCHR(mode) or stat.S_ISFIFO(mode):
        return final, True
    if stat.S_ISBLK(mode) or stat.S_ISSOCK(mode):
        raise OSError(errno.EINVAL, "not a regular file, a character device or a FIFO", os.fspath(path))
    return final, False  # a regular file; a directory fails at the rename (IsADirectoryError)


def _write_through(tmp: Path, device: Path, given: Any) -> None:
    """Copies the finished temporary file into a device or FIFO; its write error (ENOSPC from
    /dev/full, EPIPE) as OSError naming the path given."""
    try:
        with open(tmp, "rb") as src, open(device, "wb") as dst:
            shutil.copyfileobj(src, dst)
    except OSError as e:
        raise OSError(e.errno, e.strerror or str(e), os.fspath(given)) from e


@contextlib.contextmanager
def atomic_path(path: Any, suffix: str | None = None) -> Iterator[Path]:
    """Yields a temporary path beside ``path``; on a clean exit it is fsynced and renamed to
    ``path``, on any exception (KeyboardInterrupt included) it is deleted and the exception
    goes on. ``suffix`` (default: that of ``path``) keeps tools that pick the format from the
    extension (matplotlib) happy. A symlink's target is the file renamed over; a device or
    FIFO gets the temporary file's content copied into it (the temporary file then lives in
    the system's temporary directory, not in /dev)."""
    if not os.fspath(path).strip():
        raise ValueError("empty path; give a file name")  # Path("") is the current directory
    final, direct = output_target(path)
    if not direct:
        final.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{final.name}.", suffix=(final.suffix if suffix is None else suffix) + ".tmp",
                                    dir=None if direct else final.parent)  # fmt: skip
    os.close(fd)
    tmp = Path(tmp_name)
    os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp's 0600 would otherwise become the file's mode
    try:
        yield tmp
        if direct:
            _write_through(tmp, final, path)
            tmp.unlink()
            return
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, final)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def write_bytes(path: Any, data: bytes) -> Path:
    """Writes ``data`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(data)
    return Path(path)


def write_text(path: Any, text: str, encoding: str = "utf-8") -> Path:
    """Writes ``text`` to ``path`` atomically."""
    return write_bytes(path, text.encode(encoding))


def write_json(path: Any, obj: Any, **kwargs: Any) -> Path:
    """Writes ``obj`` as indented JSON (and a final newline) to ``path`` atomically."""
    kwargs.setdefault("indent", 2)
    return write_text(path, json.dumps(obj, **kwargs) + "\n")
