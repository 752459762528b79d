"""Method ``lexicographic``: exact for any number of levels, inequalities at any level,
conflicting levels, rank-deficient and redundant rows (manual 2.3).

Levels are solved in order, each as one QP (:mod:`.level_qp`) over the set of points that
keep all higher levels optimal (:mod:`.feasible_set`).  After level ``k``:

* its equality rows and its violated inequality rows (``|v_i| > tol.pin (1 + |r_i|)``) are
  pinned at ``r* = M x*`` (recomputed from ``x*``, never taken from a solver's slack) and
  eliminated from the variables by a null-space basis;
* its satisfied inequality rows are kept as constraints, relaxed to contain ``x*``.

A level that ``x*`` already satisfies (all violations zero) costs no QP.  When the null
space is exhausted, lower levels cannot change ``chi`` and are only evaluated.  The answer
is ``optimal`` when every level QP was certified, ``uncertified`` otherwise
(:mod:`.certificate`).
"""

from __future__ import annotations

import time

import numpy as np

from ..core.hierarchy import ActiveSet, Hierarchy, Level, Solution, Status
from ..core.task import violation
from .backends.base import Backend
from .certificate import finish
from .feasible_set import NO_ORIGIN, FeasibleSet, tighten_bounds
from .level_qp import LevelOutcome, LevelRows, guess_codes, solve_level
from .tolerances import Tolerances


def level_rows(level: Level, offset: int) -> LevelRows:
    """The stacked rows of ``level``, whose first row is row ``offset`` of the hierarchy."""
    M, lo, hi, w = level.stacked
    return LevelRows(M, lo, hi, w, np.arange(offset, offset + M.shape[0]))


def satisfied(rows: LevelRows, x: np.ndarray, tol: float) -> bool:
    """Whether every row holds at ``x`` to ``tol (1 + |r|)`` (then the level's optimum,
    zero, is attained)."""
    r = rows.M @ x
    return bool(np.all(np.abs(violation(r, rows.lo, rows.hi)) <= tol * (1.0 + np.abs(r))))


def box_projection(rows: LevelRows, fs: FeasibleSet) -> np.ndarray | None:
    """The exact answer of a level of simple bounds over the whole space (nothing pinned or
    retained yet), when they intersect: the projection of ``x`` onto their box (what the
    feasibility-first level QP with ``H = I`` returns).  ``None`` otherwise."""
    m = rows.M.shape[0]
    if fs.Z is not None or fs.R.shape[0] or m == 0 or np.count_nonzero(rows.M) != m:
        return None
    if not np.all(np.count_nonzero(rows.M, axis=1) == 1):
        return None
    lb, ub = fs.lb.copy(), fs.ub.copy()
    none = np.full(fs.n, NO_ORIGIN)
    tighten_bounds(rows.M, rows.lo, rows.hi, rows.origins, lb, ub, none, none.copy())
    if np.any(lb > ub):
        return None
    return np.clip(fs.x, lb, ub)


def adopt(fs: FeasibleSet, rows: LevelRows, x: np.ndarray, tol: Tolerances, last: bool = False) -> None:
    """Make the solved level part of the feasible set (see the module docstring); after the
    last level only the point is kept (nothing below needs the null space)."""
    fs.move_to(x)
    if last:
        return
    r = rows.M @ x
    v = violation(r, rows.lo, rows.hi)
    pinned = (rows.lo == rows.hi) | (np.abs(v) > tol.pin * (1.0 + np.abs(r)))
    fs.pin(rows.M[pinned], tol.rank)
    keep = ~pinned
    fs.retain(rows.M[keep], np.minimum(rows.lo, r)[keep], np.maximum(rows.hi, r)[keep],
              rows.origins[keep])


def solve_lexicographic(
    hierarchy: Hierarchy,
    backend: Backend,
    *,
    guess: np.ndarray | None = None,
    active_set_guess: ActiveSet | None = None,
    max_iterations: int | None = None,
    time_limit: float | None = None,
    tol: Tolerances,
) -> Solution:
    """Solve ``hierarchy`` lexicographically.  ``guess`` is the starting point (among equal
    optima the answer stays close to it); on early termination the answer is the point after
    the last completed level (optimal for all levels above) with status ``max_iterations`` /
    ``time_limit``."""
    t0 = time.perf_counter()
    fs = FeasibleSet(np.zeros(hierarchy.n) if guess is None else np.array(guess, dtype=float))
    iterations, backend_time, status, message = 0, 0.0, Status.OPTIMAL, ""
    outcomes: dict[int, LevelOutcome] = {}
    codes = guess_codes(hierarchy, active_set_guess)
    offset = 0
    for k, level in enumerate(hierarchy.levels):
        rows = level_rows(level, offset)
        offset += rows.M.shape[0]
        x = fs.x
        if fs.dof > 0 and not satisfied(rows, fs.x, tol.rounding):
            remaining = None if time_limit is None else time_limit - (time.perf_counter() - t0)
            if remaining is not None and remaining <= 0:
                status, message = Status.TIME_LIMIT, f"time limit reached before level {k + 1}"
                break
            x = box_projection(rows, fs)
            if x is not None:
                adopt(fs, rows, x, tol, last=k == len(hierarchy.levels) - 1)
                continue
            out = solve_level(rows, fs, backend, tol, slot=k, z0=None if guess is None else np.zeros(fs.dof),
                              guess=codes, max_iter=max_iterations,
                              time_limit=remaining if backend.supports_time_limit else None)
            iterations += out.iterations
            backend_time += out.backend_time_s
            if out.status != Status.OPTIMAL:
                # every level QP is feasible (z = 0), so "infeasible" is a backend failure
                status = Status.FAILED if out.status == Status.INFEASIBLE else out.status
                message = f"level {k + 1}: {out.message or out.status.value}"
                break
            x = out.x
            outcomes[k + 1] = out
        adopt(fs, rows, x, tol, last=k == len(hierarchy.levels) - 1)
    return finish(hierarchy, fs.x, status, tol, outcomes=outcomes, time_limit=time_limit, message=message,
                  method="lexicographic",
                  backend=backend.name, time_s=time.perf_counter() - t0, backend_time_s=backend_time,
                  iterations=iterations)
