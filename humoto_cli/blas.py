"""How many BLAS threads the control loop runs on: the environment variable
``HMT_BLAS_THREADS`` (default 1; ``default`` leaves BLAS as the process found it).  Read
without numpy, so that the console script can start OpenBLAS with the loop's one thread
before numpy is imported (:mod:`humoto_cli.cli`), and the loop limit it
(:func:`humoto_cli.sim.loop.blas_threads`) from the same reading."""

from __future__ import annotations

import os

from .errors import SettingError


def blas_threads_setting() -> int | None:
    """The loop's BLAS threads, ``None`` for ``default``; a value that is neither a positive
    number nor ``default`` is a :class:`SettingError`."""
    threads = os.environ.get("HMT_BLAS_THREADS", "1").strip()
    if threads == "default":
        return None
    if not threads.isdigit() or int(threads) < 1:
        raise SettingError(f"HMT_BLAS_THREADS: a number of threads (1, 2, ...) or 'default', not {threads!r}")
    return int(threads)
