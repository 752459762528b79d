"""The numerical tolerances of the solvers, in one place.

Every threshold that decides something about an answer — whether a row holds, whether a
level's row counts as violated, whether a backend's point is accepted, whether a KKT
certificate holds, when to warn — is a field of :class:`Tolerances`.  Relative tolerances
scale with ``1 + |value|`` of what they compare (so they are absolute near zero and
relative for large values).  The defaults are those the property tests (300 random
hierarchies on every backend, against independent references) are run with; the README
("How the lexicographic solver works") explains them.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import chain

import numpy as np

from .derived import ByIdentity


@dataclass(frozen=True)
class Tolerances:
    rounding: float = 1e-12
    """A row, bound or KKT condition *holds exactly* when its residual is at most
    ``rounding (1 + |value|)``: a satisfied level (no QP needed), the rows of a projection's
    answer, an active-set vertex taken as it is, and the polish certificate (feasibility,
    stationarity ``|H y + g + C'lam|`` scaled by ``1 + |H||y| + |g|`` and ``sqrt(n)``,
    multiplier signs).  About 4500 ulps: what dense products and factorisations of the
    sizes hmt solves (n <= a few hundred) leave, with margin; an answer within it is exact
    to rounding."""

    pin: float = 1e-8
    """An inequality row of a solved level whose violation exceeds ``pin (1 + |r|)`` is
    *pinned* at its value (it stays violated by exactly as much); below, it is retained as
    satisfied.  Polished answers are exact to ``rounding``; 1e-8 leaves four orders of
    magnitude between a real violation and rounding, and two above the 1e-9..1e-10
    accuracy at which the interior-point backends run."""

    rank: float = 1e-9
    """Pinned rows are eliminated by an SVD: a direction counts when its singular value
    exceeds ``rank`` times the largest row norm.  Between rounding (1e-16 relative) and
    ``pin``: rows that are dependent to rounding add no constraint, and a row that is
    independent by more than 1e-9 removes its direction."""

    retained: float = 1e-9
    """A projection's answer (a level of inequality rows that can all hold) is accepted when
    it leaves the retained rows of the levels above by at most ``retained (1 + |y|)``; those
    rows are then relaxed to contain it.  DAQP's own primal tolerance is 1e-6; 1e-9 accepts
    only answers whose higher levels lose less than ``pin`` would notice."""

    hard: float = 1e-7
    """Method ``qp``: level 1 holds when every row's violation is at most
    ``hard (1 + |r|)``; this decides between status ``optimal`` and ``infeasible``.  Above
    the accuracy of every backend's hard rows (interior points: ~1e-9) so that a feasible
    level 1 is never called infeasible, far below any violation a user would accept."""

    active: float = 1e-7
    """Polish: the first working set holds the constraints whose primal gap is at most
    ``active (1 + |bound|)`` (and those whose multiplier exceeds their gap).  Interior-point
    answers at tolerance 1e-9 leave gaps of ~1e-6..1e-8 on weakly bound constraints; the
    polish corrects a wrong guess by adding or dropping constraints."""

    polish_step: float = 1e-3
    """Polish: a KKT step from the input longer than ``polish_step (1 + |y|)`` is taken as
    noise amplified by a (nearly) singular KKT matrix, and the null-space method is used
    instead.  Inputs are near-optimal (1e-6 or better), so a true step is far shorter."""

    kkt_residual: float = 1e-9
    """Polish: an LU solve of the KKT system is accepted when its residual is at most
    ``kkt_residual`` scaled by the right-hand side and the matrix; the null-space method's
    working set is inconsistent when its rows miss their bounds by more than that."""

    polish_rank: float = 1e-10
    """Polish: singular values of the working set below ``polish_rank`` times the largest
    are dependent rows (dropped)."""

    flat: float = 1e-13
    """Polish: eigenvalues of the reduced Hessian below ``flat`` times the largest are
    zero curvature (the face may have no optimum along them: a ratio test follows)."""

    descent: float = 1e-9
    """Polish gives up when a working set's optimum is worse than the input by more than
    ``descent (1 + |f|)``: the working set went astray."""

    singular: float = 1e-14
    """A level's Hessian block is singular to rounding when a Cholesky pivot squared is
    below ``singular`` times its largest diagonal entry; only then is it regularised for
    backends that need a positive definite Hessian.  Ill-conditioned but regular blocks (a
    weight of 1e-6 beside 1e6) are solved as they are."""

    live_row: float = 1e-12
    """A retained row that the null-space basis makes constant (norm below ``live_row``
    times the largest) is already implied by the pinned rows and dropped."""

    widening: float = 1e-10
    """When a backend fails on a level even with regularisation, the retained rows of the
    levels above are widened by ``widening (1 + |b|) c_i``, ``c_i`` in [1, 2) — the classic
    perturbation against degenerate vertices.  The answer keeps the higher levels optimal
    to within that widening (at most 2e-10 relative, below ``pin``), is still certified, and
    the widening is reported (:attr:`Solution.widening`)."""

    closest_feasible: float = 1e-5
    """ProxQP's closest-feasible mode (used when it calls a feasible QP infeasible) is
    accepted when it violates no row or bound by more than ``closest_feasible (1 + |y|)``:
    its answers vary from run to run by ~1e-7, and the polish puts the accepted point on
    the constraints exactly (or the answer is reported uncertified)."""

    weight_ratio: float = 1e12
    """A level whose effective row weights ``w_i |M_i|^2`` span more than ``weight_ratio``
    gets a warning: in double precision (eps 2.2e-16) the small-weight directions are then
    within a few thousand ulps of the rounding of the level's gradient and may be solved
    wrongly (measured: exact up to 1e12 on every backend, wrong on some at 1e14)."""

    report_active: float = 1e-9
    """The active set reported with a solution: a row is ``lower``/``upper`` when within
    ``report_active (1 + |bound|)`` of that bound."""


DEFAULT_TOLERANCES = Tolerances()


def row_weights(M: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The effective weights ``w_i |M_i|^2`` of the rows of ``M`` (weights ``w``)."""
    return w * np.einsum("ij,ij->i", M, M)


#: whether levels of read-only rows keep their weights within a ratio (compiled structures:
#: at most 256, every entry dropped with its arrays)
_WITHIN = ByIdentity(256)


def weights_within(pairs: list[tuple[np.ndarray, np.ndarray]], ratio: float) -> bool:
    """Whether the effective row weights of every level ``(M, w)`` of ``pairs`` span at most
    ``ratio`` (:func:`within_ratio` of :func:`row_weights`), kept with the arrays when all
    are read-only (:mod:`.derived`)."""
    arrays = tuple(chain.from_iterable(pairs))
    return _WITHIN.derive(arrays, lambda: all(within_ratio(row_weights(M, w), ratio) for M, w in pairs), (ratio,))


def within_ratio(weights: np.ndarray, ratio: float) -> bool:
    """Whether the positive ``weights`` span at most ``ratio`` (see
    :attr:`Tolerances.weight_ratio`)."""
    if not weights.size:
        return True
    low = weights.min()
    if low > 0:  # (the common case: no zero rows, no mask)
        return bool(weights.max() <= ratio * low)
    positive = weights[weights > 0]
    return bool(not positive.size or positive.max() <= ratio * positive.min())
