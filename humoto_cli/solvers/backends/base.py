"""What a QP backend is: a reusable object that solves :class:`~humoto_cli.solvers.qp.QP`.

A backend keeps one native workspace per *slot* (the cascade uses one slot per level), so
that in a receding-horizon loop the same level's QP of the same size is updated in place
instead of being set up anew.
"""

from __future__ import annotations

import os
import sys
from abc import ABC, abstractmethod
from contextlib import contextmanager

import numpy as np

from ..qp import QP, QPResult
from ..tolerances import DEFAULT_TOLERANCES, Tolerances

#: A large finite stand-in for infinity, for backends that do not take ``inf``.
BIG = 1e20


_PROBES: dict[int, np.ndarray] = {}


def fingerprint(a: np.ndarray) -> float:
    """A number that changes with the numbers of ``a`` (its product with a fixed irregular
    vector): a cheap key for caches of matrices, each hit then checked by comparing the
    numbers themselves."""
    probe = _PROBES.get(a.size)
    if probe is None:  # (fractional parts of a sine: irregular numbers without numpy.random,
        # whose first use imports hashlib, hmac and secrets, ~20 ms of a fresh process)
        probe = _PROBES[a.size] = np.modf(np.sin(np.arange(1.0, a.size + 1.0) * 12.9898) * 43758.5453)[0] - 0.5
    return float(a.reshape(-1) @ probe)


class Bits:
    """The numbers of an array kept to recognise them later, bit for bit: the same bits give
    the same results, so a match is a safe cache hit (``-0.0`` and ``0.0`` differ: a miss,
    which costs only the recomputation).  Cheaper than comparing arrays."""

    __slots__ = ("shape", "dtype", "bits")

    def __init__(self, a: np.ndarray) -> None:
        self.shape, self.dtype, self.bits = a.shape, a.dtype, a.tobytes()

    def matches(self, a: np.ndarray) -> bool:
        return a.shape == self.shape and a.dtype == self.dtype and a.tobytes() == self.bits

    def array(self) -> np.ndarray:
        """The kept numbers as a (read-only) array."""
        return np.frombuffer(self.bits, dtype=self.dtype).reshape(self.shape)


def finite(b: np.ndarray, big: float = BIG) -> np.ndarray:
    """``b`` with ``+-inf`` replaced by ``+-big``."""
    return np.minimum(np.maximum(b, -big), big)


class Backend(ABC):
    """A QP solver.  ``exact``: an active-set method whose optimal points are exact to
    rounding; ``needs_pd``: the Hessian must be positive definite.  A failed solve's
    :attr:`QPResult.message` says in words what the library reported (and its own code)."""

    name: str = ""
    exact: bool = False
    needs_pd: bool = False
    supports_time_limit: bool = False
    #: an active-set method that keeps a workspace per Hessian with its final working set, and
    #: starts a solve given no active-set guess from there (:meth:`has_working_set`)
    keeps_working_sets: bool = False

    def __init__(self, tolerances: Tolerances = DEFAULT_TOLERANCES) -> None:
        self.tolerances = tolerances

    @abstractmethod
    def solve(
        self,
        qp: QP,
        *,
        slot: int = 0,
        y0: np.ndarray | None = None,
        active: tuple[np.ndarray, np.ndarray] | None = None,
        max_iter: int | None = None,
        time_limit: float | None = None,
    ) -> QPResult:
        """Solve ``qp``.  ``y0`` is a solution guess, ``active`` an active-set guess
        (activation codes of the general rows and of the bounds); backends use what they
        can and ignore the rest.  ``time_limit`` in seconds."""

    def has_working_set(self, slot: int, H: np.ndarray, m: int) -> bool:
        """Whether this backend keeps, in ``slot``, the final working set of a solve on a
        Hessian of ``H``'s numbers with ``m`` general rows, and starts the next such solve
        given no active-set guess from there (an active-set method that keeps a workspace
        per Hessian: a receding horizon's earlier steps on the same Hessian).  ``H`` is a kept
        Hessian (:attr:`~humoto_cli.solvers.qp.QP.kept_H`: its numbers never change).  Others:
        never."""
        return False


@contextmanager
def stdout_silenced():
    """File descriptor 1 pointed at /dev/null for the duration: some solver libraries print
    from C on stdout (HiGHS's banner, OSQP's polish notes), which is for results
    (``hmt solve --json``)."""
    sys.stdout.flush()
    saved, null = os.dup(1), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(null)
