"""SIGTERM and SIGHUP handled like Ctrl-C by the ``hmt`` command.

:func:`install` makes SIGINT, SIGTERM and SIGHUP raise :class:`Interrupted` (a
``KeyboardInterrupt``, so every ``except KeyboardInterrupt`` and every cleanup that runs on
``BaseException`` treats them alike: a partial output is removed).  The first signal raises;
later ones are ignored so that the cleanup it starts is not itself interrupted.  The exit
code is the shell's ``128 + signal number``: 130 (SIGINT), 143 (SIGTERM), 129 (SIGHUP).

Only the console script (:func:`main`) installs the handlers, before it imports the command
line; importing the package changes nothing.
"""

from __future__ import annotations

import signal
import sys

HANDLED = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
received: int | None = None  # the signal that arrived, if any


class Interrupted(KeyboardInterrupt):
    """A handled signal arrived (``signum``)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _raise(signum: int, _frame) -> None:
    global received
    received = signum
    for sig in HANDLED:
        signal.signal(sig, signal.SIG_IGN)
    raise Interrupted(signum)


def install() -> None:
    """Raise :class:`Interrupted` on the first SIGINT, SIGTERM or SIGHUP; a signal ignored
    when the process started (``nohup``, a background job) stays ignored."""
    for sig in HANDLED:
        if signal.getsignal(sig) is not signal.SIG_IGN:
            signal.signal(sig, _raise)


def exit_code(exc: BaseException | None = None) -> int:
    """``128 + signum`` of ``exc`` (:class:`Interrupted`), else of the signal received;
    130 for a plain ``KeyboardInterrupt``."""
    return 128 + getattr(exc, "signum", received or signal.SIGINT)
