"""The QP that every backend solves, and what a backend returns.

    minimise    1/2 y' H y + g' y
    subject to  l <= C y <= u        (general rows; l_i == u_i is an equality row)
                lb <= y <= ub        (simple bounds)

Two-sided rows stay two-sided (manual 2.5.2.1); bounds stay bounds (2.5.2.2).  Infinite
bounds are ``+-inf``.  Activation codes, per general row and per bound: ``-1`` at the lower
bound, ``+1`` at the upper bound, ``2`` equality, ``0`` inactive (those of
:attr:`~humoto_cli.core.hierarchy.Solution.active_codes`).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np

from ..core.hierarchy import CODE_EQUALITY as EQUALITY
from ..core.hierarchy import CODE_INACTIVE as INACTIVE
from ..core.hierarchy import CODE_LOWER as LOWER
from ..core.hierarchy import CODE_UPPER as UPPER
from ..core.hierarchy import Status


@dataclass
class QP:
    H: np.ndarray
    g: np.ndarray
    C: np.ndarray
    l: np.ndarray
    u: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    #: ``H`` is an array that its maker keeps and never writes (a cached Hessian): a backend
    #: may take the same object for the same numbers
    kept_H: bool = False
    #: what ``H``'s maker knows it shares with an earlier kept Hessian (:class:`SharedBlock`),
    #: or ``None``
    shares: SharedBlock | None = None

    @property
    def n(self) -> int:
        return self.g.size

    @property
    def m(self) -> int:
        return self.C.shape[0]

    def objective(self, y: np.ndarray) -> float:
        return float(0.5 * y @ self.H @ y + self.g @ y)

    def infeasibility(self, y: np.ndarray) -> float:
        """Largest violation of a row or a bound at ``y`` (0 when feasible)."""
        worst = 0.0
        if self.m:
            r = self.C @ y
            worst = max(worst, float(np.max(np.maximum(self.l - r, r - self.u), initial=0.0)))
        if self.n:
            worst = max(worst, float(np.max(np.maximum(self.lb - y, y - self.ub), initial=0.0)))
        return worst

    def activation(self, y: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
        """Activation codes of rows and bounds at ``y`` (a gap of at most ``tol*(1+|b|)``)."""
        return (
            _activation(self.C @ y if self.m else np.zeros(0), self.l, self.u, tol),
            _activation(y, self.lb, self.ub, tol),
        )


class SharedBlock:
    """A kept Hessian ``H`` (:attr:`QP.kept_H`) made from an earlier one by recomputing its
    rows and columns from ``k`` on (:class:`.lexicographic._Squares`): ``H[:k, :k]`` holds the
    earlier one's numbers, bit for bit.  The earlier one is held by a weak reference (the
    block is known while it lives; no Hessian is kept alive for it)."""

    __slots__ = ("_earlier", "k")

    def __init__(self, earlier: np.ndarray, k: int) -> None:
        self._earlier, self.k = weakref.ref(earlier), k

    def block(self, H: np.ndarray) -> int | None:
        """``k`` when ``H`` is the earlier Hessian (the array, or a view of all of it), else ``None``."""
        earlier = self._earlier()
        if earlier is not None and (H is earlier or (H.base is earlier and H.shape == earlier.shape
                                                      and H.strides == earlier.strides)):
            return self.k  # (a view of the same shape and strides: of the same memory)
        return None


def _activation(r: np.ndarray, lo: np.ndarray, hi: np.ndarray, tol: float) -> np.ndarray:
    act = np.zeros(r.size, dtype=np.int8)
    with np.errstate(invalid="ignore"):
        at_lo = np.isfinite(lo) & (r - lo <= tol * (1 + np.abs(lo)))
        at_hi = np.isfinite(hi) & (hi - r <= tol * (1 + np.abs(hi)))
    act[at_lo] = LOWER
    act[at_hi & ~at_lo] = UPPER
    act[at_hi & at_lo & (np.abs(r - hi) < np.abs(r - lo))] = UPPER
    act[lo == hi] = EQUALITY
    return act


@dataclass
class QPResult:
    y: np.ndarray | None
    status: Status
    iterations: int = 0
    time_s: float = 0.0  # wall time of the backend call alone
    message: str = ""
    #: multipliers (>= 0) of the lower and upper sides of the rows then the bounds, from
    #: backends that have them (interior point codes): they identify the active set better
    #: than primal gaps do, which are ~1e-6 for weakly bound constraints at tolerance 1e-9
    duals: tuple[np.ndarray, np.ndarray] | None = None
    #: an active-set backend's multipliers of the bounds then the rows at its final working
    #: set: negative where a bound or row is in it at its lower side, positive at its upper
    #: side, zero off it (rows with equal sides are always in it, at either side)
    multipliers: np.ndarray | None = None
    #: the largest violation of a row or a bound at ``y`` (:meth:`QP.infeasibility`) when the
    #: backend measured it on the answer (the kept factor's checks), else ``None``: the caller
    #: measures it itself
    infeasibility: float | None = None
