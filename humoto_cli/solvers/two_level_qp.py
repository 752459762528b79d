"""Method ``qp``: a two-level hierarchy cast as one QP (manual 2.4).

Level 1 is hard: its equality rows are eliminated (least squares for a consistent right-hand
side, then a null-space basis, so dependent rows are harmless) and its inequality rows are
constraints.  Level 2 is the objective (its inequality rows, if any, through slacks).

The manual notes that this is only correct when level 1 is feasible.  hmt never approximates:
whenever the backend returns no optimum (an infeasibility report, an iteration limit, a
failure, an answer that violates level 1), level 1 is solved alone as a least-violation
problem, which decides: status ``infeasible`` with that least-violation point, or — for an
infeasibility report on a feasible level 1 (an ill-conditioned regularised QP) — a retry
with larger proximal weights.  Level 1 is never widened.
"""

from __future__ import annotations

import time

import numpy as np

from ..core.hierarchy import ActiveSet, Hierarchy, Solution, Status
from ..core.task import violation
from .backends.base import Backend
from .certificate import finish
from .feasible_set import FeasibleSet
from .lexicographic import level_rows
from .level_qp import LevelOutcome, LevelRows, guess_codes, solve_level
from .tolerances import Tolerances


def _hard_violation(rows: LevelRows, x: np.ndarray) -> float:
    r = rows.M @ x
    v = np.abs(violation(r, rows.lo, rows.hi)) / (1.0 + np.abs(r))
    return float(np.max(v, initial=0.0))


def solve_two_level_qp(
    hierarchy: Hierarchy,
    backend: Backend,
    *,
    guess: np.ndarray | None = None,
    active_set_guess: ActiveSet | np.ndarray | None = None,
    max_iterations: int | None = None,
    time_limit: float | None = None,
    tol: Tolerances,
    workspace=None,
) -> Solution:
    """Solve the two-level ``hierarchy`` as one QP (see the module docstring); ``workspace``:
    a :class:`~humoto_cli.solvers.lexicographic.Workspace` kept between solves."""
    if len(hierarchy.levels) != 2:
        raise ValueError(f"method 'qp' needs exactly two levels, the hierarchy has {len(hierarchy.levels)}")
    t0 = time.perf_counter()
    n = hierarchy.n
    hard = level_rows(hierarchy.levels[0], 0)
    objective = level_rows(hierarchy.levels[1], hard.M.shape[0])
    codes = guess_codes(hierarchy, active_set_guess() if callable(active_set_guess) else active_set_guess)
    start = np.zeros(n) if guess is None else np.array(guess, dtype=float)
    eq = hard.lo == hard.hi
    E, e = hard.M[eq], hard.lo[eq]
    x0 = start + (np.linalg.lstsq(E, e - E @ start, rcond=None)[0] if eq.any() else 0.0)
    info = dict(method="qp", backend=backend.name, iterations=0, backend_time_s=0.0)

    def account(out):
        info["iterations"] += out.iterations
        info["backend_time_s"] += out.backend_time_s
        return out

    least_violation = []  # level 1 alone, solved at most once: [point or None]

    def level_1_feasible() -> bool | None:
        """Whether level 1 can hold, from its least-violation point (None: that solve failed)."""
        if not least_violation:
            out = account(solve_level(hard, FeasibleSet(np.zeros(n)), backend, tol, slot=1))
            least_violation.append(out.x if out.status == Status.OPTIMAL else None)
        x1 = least_violation[0]
        return None if x1 is None else _hard_violation(hard, x1) <= tol.hard

    status, message = Status.OPTIMAL, ""
    outcomes: dict[int, LevelOutcome] = {}
    x = x0
    if eq.any() and np.max(np.abs(E @ x0 - e) / (1.0 + np.abs(e))) > tol.hard:
        status, message = Status.INFEASIBLE, "the equalities of level 1 are inconsistent"
    else:
        fs = FeasibleSet(x0)
        fs.pin(E, tol.rank)
        fs.retain(hard.M[~eq], hard.lo[~eq], hard.hi[~eq], hard.origins[~eq])
        z0 = None if guess is None else (start - x0 if fs.Z is None else fs.Z.T @ (start - x0))

        def solve(retry_on):  # level 1 is never widened
            return account(solve_level(objective, fs, backend, tol, slot=0, z0=z0, guess=codes,
                                       max_iter=max_iterations, time_limit=time_limit, widen=False,
                                       retry_on=retry_on, cache=None if workspace is None else workspace.hessian(0)))

        out = solve((Status.FAILED,))
        if out.status in (Status.INFEASIBLE, Status.MAX_ITERATIONS) and max_iterations is None \
                and level_1_feasible() is not False:
            # level 1 can hold: the report came from an ill-conditioned QP, retry up the ladder
            out = solve((Status.INFEASIBLE, Status.FAILED, Status.MAX_ITERATIONS))
        status, message = out.status, out.message
        if out.status == Status.OPTIMAL:
            x = out.x
            outcomes[2] = out
            if _hard_violation(hard, x) > tol.hard:
                status, message = Status.FAILED, "the backend's answer violates level 1"
    if status != Status.OPTIMAL:
        feasible = level_1_feasible()
        if feasible is False:
            status, message, x = Status.INFEASIBLE, "level 1 is infeasible", least_violation[0]
        elif status == Status.INFEASIBLE:
            status, message = Status.FAILED, f"backend reported infeasible, but level 1 is feasible ({message})"
    return finish(hierarchy, x, status, tol, outcomes=outcomes, time_limit=time_limit, message=message,
                  time_s=time.perf_counter() - t0, **info)
