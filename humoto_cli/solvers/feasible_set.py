"""The set of points that keep every level solved so far optimal, in reduced coordinates.

After level ``k`` of a lexicographic hierarchy is solved with optimal violations ``w*``
(unique: the level's cost is strictly convex in ``w``), the points that keep it optimal are

    { x in F_{k-1} :  M_i x = r_i*            for equality rows and violated rows,
                      lo_i <= M_i x <= hi_i   for satisfied inequality rows }

with ``r* = M x*``.  This module keeps that set as

    x = x* + Z z,   Z an orthonormal basis of the null space of all pinned rows,
    plus the retained inequality rows (general rows, and simple rows as bounds on x).

Pinned rows never reach a QP backend as constraints: they are eliminated through ``Z`` (an
SVD with a rank threshold), so redundant or conflicting pinned rows — the degenerate
constraints that make a naive cascade fail — simply vanish.  Retained rows are relaxed to
contain ``x*``, so ``z = 0`` is always feasible for the next level.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.task import distinct

#: origins of rows and bounds: the index of the row in the hierarchy's stacked rows (levels
#: in order, tasks in order inside a level), -1 for none; an integer array
Origins = np.ndarray
NO_ORIGIN = -1


@dataclass
class FeasibleSet:
    x: np.ndarray
    Z: np.ndarray | None = None  # None: the identity (nothing pinned yet)
    R: np.ndarray = field(default=None)  # retained general rows (x-space)
    R_lo: np.ndarray = field(default=None)
    R_hi: np.ndarray = field(default=None)
    R_origin: Origins = field(default=None)
    lb: np.ndarray = field(default=None)  # retained bounds on x
    ub: np.ndarray = field(default=None)
    lb_origin: Origins = field(default=None)  # the row each bound comes from
    ub_origin: Origins = field(default=None)

    def __post_init__(self) -> None:
        n = self.x.size
        if self.R is None:
            self.R, self.R_lo, self.R_hi = np.zeros((0, n)), np.zeros(0), np.zeros(0)
            self.R_origin = np.zeros(0, dtype=int)
        if self.lb is None:
            self.lb, self.ub = np.full(n, -np.inf), np.full(n, np.inf)
            self.lb_origin, self.ub_origin = np.full(n, NO_ORIGIN), np.full(n, NO_ORIGIN)

    @property
    def n(self) -> int:
        return self.x.size

    @property
    def dof(self) -> int:
        """Dimension of the reduced coordinates ``z``."""
        return self.n if self.Z is None else self.Z.shape[1]

    def reduce(self, M: np.ndarray) -> np.ndarray:
        """Rows ``M`` of x-space expressed in ``z``: ``M Z``."""
        return M if self.Z is None else M @ self.Z

    def lift(self, z: np.ndarray) -> np.ndarray:
        """``x* + Z z``."""
        return self.x + (z if self.Z is None else self.Z @ z)

    # -- changing the set -----------------------------------------------------------------
    def pin(self, P: np.ndarray, rank_tol: float) -> None:
        """Keep ``P x`` at its current value: remove the directions ``P`` sees from ``Z``.

        A direction counts when its singular value exceeds ``rank_tol`` times the largest
        row norm of ``P`` (so rows that are dependent on earlier pinned rows add nothing).
        """
        if P.shape[0] == 0 or self.dof == 0:
            return
        Pz = self.reduce(P)
        scale = max(1.0, float(np.max(np.linalg.norm(P, axis=1))))
        _, s, vt = np.linalg.svd(Pz, full_matrices=True)
        rank = int(np.sum(s > rank_tol * scale))
        if rank == 0:
            return
        basis = vt[rank:].T
        self.Z = basis if self.Z is None else self.Z @ basis

    def retain(self, M: np.ndarray, lo: np.ndarray, hi: np.ndarray, origins: Origins) -> None:
        """Add inequality rows ``lo <= M x <= hi``; rows with one non-zero become bounds."""
        bounded = np.isfinite(lo) | np.isfinite(hi)
        M, lo, hi, origins = M[bounded], lo[bounded], hi[bounded], origins[bounded]
        simple = tighten_bounds(M, lo, hi, origins, self.lb, self.ub, self.lb_origin, self.ub_origin)
        nz = M != 0
        keep = ~simple & nz.any(axis=1)
        if keep.any():
            self.R = np.vstack([self.R, M[keep]])
            self.R_lo = np.concatenate([self.R_lo, lo[keep]])
            self.R_hi = np.concatenate([self.R_hi, hi[keep]])
            self.R_origin = np.concatenate([self.R_origin, origins[keep]])

    def move_to(self, x: np.ndarray) -> None:
        """Make ``x`` the current point and relax the retained rows and bounds to contain it
        (by rounding-sized amounts), so that ``z = 0`` stays feasible."""
        self.x = x
        r = self.R @ x
        np.minimum(self.R_lo, r, out=self.R_lo)
        np.maximum(self.R_hi, r, out=self.R_hi)
        np.minimum(self.lb, x, out=self.lb)
        np.maximum(self.ub, x, out=self.ub)

    # -- the retained set in reduced coordinates ------------------------------------------
    def constraints(self, live_tol: float, relax: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray, Origins, np.ndarray, np.ndarray, Origins, Origins]:
        """The retained set as constraints on ``z``: general rows ``(C, l, u, origins)`` and
        bounds ``(lb, ub, lb_origins, ub_origins)``.  With ``Z`` the identity the bounds on
        ``x`` stay bounds; otherwise they become rows ``Z_j z``.  Rows that ``Z`` makes
        constant (``||R_i Z|| <= live_tol`` times the largest, already implied by pinned
        rows) are dropped.

        ``relax > 0`` widens every retained bound ``b`` by ``relax (1 + |b|) c_i`` with
        ``c_i`` in [1, 2) varying from row to row: the classic perturbation that removes
        degenerate vertices (more active rows than their rank at ``x*``), on which dual
        active-set codes report feasible problems as infeasible."""
        d = self.dof
        r = self.R @ self.x
        C, lo, hi, orig = self.reduce(self.R), _widen(self.R_lo, -relax) - r, _widen(self.R_hi, relax) - r, self.R_origin
        lb, ub = _widen(self.lb, -relax), _widen(self.ub, relax)
        if self.Z is None:
            return C, lo, hi, orig, lb - self.x, ub - self.x, self.lb_origin, self.ub_origin
        bounded = np.flatnonzero(np.isfinite(self.lb) | np.isfinite(self.ub))
        C = np.vstack([C, self.Z[bounded]])
        lo = np.concatenate([lo, lb[bounded] - self.x[bounded]])
        hi = np.concatenate([hi, ub[bounded] - self.x[bounded]])
        orig = np.concatenate([orig, np.where(self.lb_origin[bounded] >= 0, self.lb_origin[bounded], self.ub_origin[bounded])])
        norms = np.linalg.norm(C, axis=1) if C.shape[0] else np.zeros(0)
        live = norms > live_tol * max(1.0, float(np.max(norms, initial=0.0)))
        none = np.full(d, NO_ORIGIN)
        return C[live], lo[live], hi[live], orig[live], np.full(d, -np.inf), np.full(d, np.inf), none, none


def _widen(b: np.ndarray, relax: float) -> np.ndarray:
    """``b + relax (1 + |b|) c_i`` with ``c_i = 1 + frac(0.618... i)`` (row-varying)."""
    if relax == 0.0 or b.size == 0:
        return b
    c = 1.0 + np.modf(0.6180339887498949 * np.arange(b.size))[0]
    return b + relax * (1.0 + np.abs(b)) * c


def tighten_bounds(M: np.ndarray, lo: np.ndarray, hi: np.ndarray, origins: Origins, lb: np.ndarray,
                   ub: np.ndarray, lb_origin: Origins, ub_origin: Origins) -> np.ndarray:
    """Intersect the bounds ``lb <= y <= ub`` (in place) with the rows of ``M`` that have a
    single non-zero: ``lo <= g y_j <= hi`` is ``lo/g <= y_j <= hi/g`` (swapped for ``g < 0``).
    The origin of each bound follows its tightest row.  Returns the mask of those rows."""
    nz = M != 0
    simple = nz.sum(axis=1) == 1
    rows = np.flatnonzero(simple)
    if rows.size:
        cols = np.argmax(nz[rows], axis=1)
        tighten_simple(rows, cols, M[rows, cols], distinct(cols), lo, hi, origins,
                       lb, ub, lb_origin, ub_origin)
    return simple


def tighten_simple(rows: np.ndarray, cols: np.ndarray, g: np.ndarray, unique: bool, lo: np.ndarray,
                   hi: np.ndarray, origins: Origins, lb: np.ndarray, ub: np.ndarray, lb_origin: Origins,
                   ub_origin: Origins) -> None:
    """:func:`tighten_bounds` for the simple rows ``rows`` of a matrix, known: row ``rows[i]``
    has its one non-zero ``g[i]`` in column ``cols[i]`` (``unique``: no column twice)."""
    blo = np.where(g > 0, lo[rows], hi[rows]) / g
    bhi = np.where(g > 0, hi[rows], lo[rows]) / g
    orig = origins[rows]
    if unique:  # one row per column: no order to respect
        tighter = blo > lb[cols]
        lb[cols[tighter]], lb_origin[cols[tighter]] = blo[tighter], orig[tighter]
        tighter = bhi < ub[cols]
        ub[cols[tighter]], ub_origin[cols[tighter]] = bhi[tighter], orig[tighter]
        return
    # fancy assignment applies in order: sorted, the tightest bound of a column wins
    up = np.argsort(blo, kind="stable")
    tighter = blo[up] > lb[cols[up]]
    lb[cols[up][tighter]] = blo[up][tighter]
    lb_origin[cols[up][tighter]] = orig[up][tighter]
    down = np.argsort(-bhi, kind="stable")
    tighter = bhi[down] < ub[cols[down]]
    ub[cols[down][tighter]] = bhi[down][tighter]
    ub_origin[cols[down][tighter]] = orig[down][tighter]
