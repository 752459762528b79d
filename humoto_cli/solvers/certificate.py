"""What a solve's answer is: the status, its certificate and its warnings.

Both methods end here.  A solve that completed is ``optimal`` only when every level solved
by a QP is certified (exact by construction, or a KKT certificate from the polish);
otherwise it is ``uncertified``, with the levels and reasons.  Warnings say what a
certified answer still depends on: retained rows widened for a backend
(:attr:`Tolerances.widening`), and levels whose weights span more than double precision
resolves (:attr:`Tolerances.weight_ratio`).
"""

from __future__ import annotations

import numpy as np

from ..core.hierarchy import Hierarchy, Solution, Status
from .level_qp import LevelOutcome
from .tolerances import Tolerances, row_weights, within_ratio


def finish(hierarchy: Hierarchy, x: np.ndarray, status: Status, tol: Tolerances, *,
           outcomes: dict[int, LevelOutcome], time_limit: float | None, message: str = "",
           row_values: list[np.ndarray] | None = None, weights_checked: bool = False,
           objectives: list[float | None] | None = None, **info) -> Solution:
    """The :class:`Solution` at ``x``; ``outcomes``: level number (from 1) -> the outcome of
    its QP, for the levels that needed one.  A solve that took longer than ``time_limit``
    (backends check their limit while iterating, not while setting up) gets a warning.
    ``row_values``: each level's ``M x`` when the caller has them; ``weights_checked``: the
    caller knows that no level's weights span more than :attr:`Tolerances.weight_ratio`;
    ``objectives``: those the caller knows (:meth:`Solution.evaluate`).  The violations and
    the active set of the answer are computed when first read (:class:`Solution`)."""
    uncertified, widened = {}, {}
    for k, o in outcomes.items():  # (one pass: a one-QP answer has one outcome, certified)
        if not o.certified:
            uncertified[k] = o
        if o.widening > 0:
            widened[k] = o.widening
    reason = "; ".join([f"level {k}: {o.message}" for k, o in uncertified.items()]) if uncertified else ""
    if status == Status.OPTIMAL and uncertified:
        status = Status.UNCERTIFIED
        message = message or reason
    elif status != Status.OPTIMAL:
        reason = message or status.value
    warnings = [f"level {k}: the retained rows of the levels above were widened by {w:g} (relative) "
                f"for the backend; they hold to within that" for k, w in widened.items()] if widened else []
    if time_limit is not None and info["time_s"] > time_limit:
        warnings.append(f"the solve took {info['time_s']:.3g} s, beyond its time limit of {time_limit:g} s "
                        f"(backends check their limit while iterating, not while setting up)")
    solution = Solution(x, status, message=message, uncertified_reason=reason,
                        widening=max(widened.values()) if widened else 0.0, warnings=warnings,
                        **info).evaluated(hierarchy, tol.report_active, row_values, objectives)
    if not weights_checked:
        solution.warnings.extend(weight_warnings(hierarchy, solution, tol.weight_ratio))
    return solution


def weight_warnings(hierarchy: Hierarchy, solution: Solution, ratio: float) -> list[str]:
    """A warning for each level whose effective row weights ``w_i |M_i|^2`` span more than
    ``ratio``, over the rows that shape its optimum at the answer: equality rows and
    violated inequality rows (satisfied inequality rows add neither cost nor gradient, so
    their weights do not matter)."""
    out = []
    for k, level in enumerate(hierarchy.levels, start=1):
        M, lo, hi, w = level.stacked
        eff = row_weights(M, w)
        if within_ratio(eff, ratio):
            continue  # the span over all rows bounds that over any of them: no warning
        result = solution.levels[k - 1]
        if result.objective == 0.0:
            continue  # every row holds: the weights decide nothing
        v = np.concatenate([t.violation for t in result.tasks.values()])
        shaping = (lo == hi) | (v != 0)
        eff = eff[shaping]
        if not within_ratio(eff, ratio):
            eff = eff[eff > 0]
            out.append(f"level {k}: its weights (w |row|^2) span {eff.max() / eff.min():.1e}, beyond the {ratio:.0e} "
                       f"that double precision resolves: its small-weight tasks may be solved inexactly "
                       f"(put them on a lower level)")
    return out
