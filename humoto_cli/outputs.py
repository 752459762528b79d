"""The files the commands write: refused before any work when writing them would destroy
something, and written atomically.

Refused: an output that is one of the command's inputs (the same file, through any name or
link), that exists and is not a regular file (a symlink, a FIFO, a device, a directory:
replacing it by a regular file would lose it), or whose directory does not exist.  Written:
to a hidden temporary file next to the target (``.NAME.PID.partial``), renamed onto it when
complete, removed when anything (an error, a signal) interrupts the writing.
"""

from __future__ import annotations

import os
import stat
from contextlib import contextmanager
from pathlib import Path
from typing import Iterable, Iterator

_KINDS = ((stat.S_ISLNK, "a symbolic link"), (stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


class OutputRefused(ValueError):
    """Writing this output would destroy an input or a file that is not a regular one."""


def check_output(path: Path, inputs: Iterable[Path] = ()) -> None:
    """Raise :class:`OutputRefused` unless ``path`` can be written without loss."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        mode = None
    if mode is not None and not stat.S_ISREG(mode):
        kind = next((name for test, name in _KINDS if test(mode)), "not a regular file")
        raise OutputRefused(f"{path}: exists and is {kind}; refusing to replace it (choose another output path)")
    if mode is not None:
        for source in inputs:
            if Path(source).exists() and os.path.samefile(path, source):
                raise OutputRefused(f"{path}: is an input of this command ({source}); refusing to overwrite it")
    parent = path.parent
    if not parent.is_dir():
        raise OutputRefused(f"cannot write {path}: no such directory {parent}")


def partial_path(path: Path) -> Path:
    """The hidden temporary name ``path`` is written under until it is complete."""
    return path.with_name(f".{path.name}.{os.getpid()}.partial")


@contextmanager
def atomic_output(path: Path) -> Iterator[Path]:
    """A temporary path to write; renamed onto ``path`` when the block completes, removed
    otherwise."""
    tmp = partial_path(path)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
