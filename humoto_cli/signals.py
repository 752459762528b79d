"""SIGTERM and SIGHUP handled like Ctrl-C by the ``hmt`` command.

:func:`install` makes SIGINT, SIGTERM and SIGHUP raise :class:`Interrupted` (a
``KeyboardInterrupt``, so every ``except KeyboardInterrupt`` and every cleanup that runs on
``BaseException`` treats them alike: a partial output is removed).  The first signal raises;
later ones are ignored so that the cleanup it starts is not itself interrupted.  The exit
code is the shell's ``128 + signal number``: 130 (SIGINT), 143 (SIGTERM), 129 (SIGHUP).

A signal can land while Python runs a callback that cannot pass an exception on (an import
lock's weakref callback, a ``__del__``, a garbage-collector callback): Python would print the
:class:`Interrupted` as "Exception ignored" with a traceback and go on.  The unraisable hook
that :func:`install` delivers it again instead: the handler is restored and the signal sent
anew a millisecond later, from a timer thread (sent at once, it would be handled inside the
hook, which cannot raise either), so that it interrupts the code that called the callback.

Only the console script (:func:`main`) installs the handlers, before it imports the command
line; importing the package changes nothing.
"""

from __future__ import annotations

import os
import signal
import sys
import threading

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


_installed: set[int] = set()  # the signals install() handles (it runs again in cli.run())


def _redeliver(unraisable, _default=sys.unraisablehook) -> None:
    """``sys.unraisablehook``: an :class:`Interrupted` raised where it could not propagate
    is raised again by its signal (see the module docstring); anything else as Python does."""
    exc = unraisable.exc_value
    if not isinstance(exc, Interrupted):
        _default(unraisable)
        return
    for sig in _installed:
        signal.signal(sig, _raise)
    threading.Timer(0.001, os.kill, (os.getpid(), exc.signum)).start()


def install() -> None:
    """Raise :class:`Interrupted` on the first SIGINT, SIGTERM or SIGHUP; a signal ignored
    when the process started (``nohup``, a background job) stays ignored."""
    for sig in HANDLED:
        if signal.getsignal(sig) is not signal.SIG_IGN:
            signal.signal(sig, _raise)
            _installed.add(sig)
    sys.unraisablehook = _redeliver


def exit_code(exc: BaseException | None = None) -> int:
    """``128 + signum`` of ``exc`` (:class:`Interrupted`), else of the signal received;
    130 for a plain ``KeyboardInterrupt``."""
    return 128 + getattr(exc, "signum", received or signal.SIGINT)
