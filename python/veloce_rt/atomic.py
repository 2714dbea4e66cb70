"""Atomic file output: every file veloce-rt writes goes through here.

A file is written to a temporary name in its own directory (``.<name>.<random>.tmp``),
flushed to disk and renamed over the final name, so a reader sees either the old file or the
complete new one, never a half-written one: a full disk, a read-only directory or a Ctrl-C
leaves the previous state (and no temporary file) behind.

- ``atomic_path(path)``: a context manager giving a temporary path to write with any library
  (``fig.savefig``, ``zipfile``); renamed on success, deleted on failure.
- ``write_text(path, text)``, ``write_bytes(path, data)``, ``write_json(path, obj)``.

A result directory is complete only once its ``manifest.json`` exists: the experiment writers
remove a stale manifest before they start and write the new one last (``resultdir.py``).
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _umask()


@contextlib.contextmanager
def atomic_path(path: Any, suffix: str | None = None) -> Iterator[Path]:
    """Yields a temporary path beside ``path``; on a clean exit it is fsynced and renamed to
    ``path``, on any exception (KeyboardInterrupt included) it is deleted and the exception
    goes on. ``suffix`` (default: that of ``path``) keeps tools that pick the format from the
    extension (matplotlib) happy."""
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{final.name}.", suffix=(final.suffix if suffix is None else suffix) + ".tmp",
                                    dir=final.parent)  # fmt: skip
    os.close(fd)
    tmp = Path(tmp_name)
    os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp's 0600 would otherwise become the file's mode
    try:
        yield tmp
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
