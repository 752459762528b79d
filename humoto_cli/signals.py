"""SIGTERM and SIGHUP handled like Ctrl-C by the ``hmt`` command.

:func:`install` makes SIGINT, SIGTERM and SIGHUP raise :class:`Interrupted` (a
``KeyboardInterrupt``, so every ``except KeyboardInterrupt`` and every cleanup that runs on
``BaseException`` treats them alike: a partial output is removed).  The first signal raises;
later ones are ignored so that the cleanup it starts is not itself interrupted.  The exit
code is the shell's ``128 + signal number``: 130 (SIGINT), 143 (SIGTERM), 129 (SIGHUP).

A signal can land while Python runs a callback that cannot pass an exception on (an import
lock's weakref callback, a ``__del__``, a garbage-collector callback): Python would print the
:class:`Interrupted` as "Exception ignored" with a traceback and go on.  The unraisable hook
that :func:`install` delivers it again instead: it arms the process's real-time timer, whose
SIGALRM :data:`REDELIVERY_S` later raises the same :class:`Interrupted` in the code that
called the callback (raised at once, it would be inside the hook, which cannot raise either;
arming the timer is one system call: nothing in the hook waits, so nothing can be
interrupted there; a timer thread's start waited, and a signal landed in that wait).

Only the console script (:func:`main`) installs the handlers, before it imports the command
line; importing the package changes nothing.
"""

from __future__ import annotations

import signal
import sys
from functools import partial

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


#: how long after an :class:`Interrupted` that could not propagate it is raised again (s)
REDELIVERY_S = 0.005


def _redeliver(unraisable, _default=sys.unraisablehook) -> None:
    """``sys.unraisablehook``: an :class:`Interrupted` raised where it could not propagate
    is raised again by SIGALRM (see the module docstring); anything else as Python does."""
    exc = unraisable.exc_value
    if not isinstance(exc, Interrupted):
        _default(unraisable)
        return
    signal.signal(signal.SIGALRM, partial(_alarm, exc.signum))
    signal.setitimer(signal.ITIMER_REAL, REDELIVERY_S)


def _alarm(signum: int, _alarm_signum: int, _frame) -> None:
    """The redelivery's SIGALRM: :class:`Interrupted` of the signal that arrived (``signum``).
    SIGALRM is then ignored: the command is stopping (hmt arms the real-time timer for
    nothing else, and the handlers are installed by the console script only)."""
    signal.signal(signal.SIGALRM, signal.SIG_IGN)
    raise Interrupted(signum)


def install() -> None:
    """Raise :class:`Interrupted` on the first SIGINT, SIGTERM or SIGHUP; a signal ignored
    when the process started (``nohup``, a background job) stays ignored."""
    for sig in HANDLED:
        if signal.getsignal(sig) is not signal.SIG_IGN:
            signal.signal(sig, _raise)
    sys.unraisablehook = _redeliver


def exit_code(exc: BaseException | None = None) -> int:
    """``128 + signum`` of ``exc`` (:class:`Interrupted`), else of the signal received;
    130 for a plain ``KeyboardInterrupt``."""
    return 128 + getattr(exc, "signum", received or signal.SIGINT)
