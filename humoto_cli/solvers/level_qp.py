"""One level of a hierarchy as a QP over the current feasible set (manual 2.3, (2.3)).

Level rows ``lo <= M x <= hi`` with weights ``w``; over ``x = x* + Z z``:

* an equality row (``lo == hi = b``) contributes ``w (M_i Z z + M_i x* - b)^2`` directly
  (ordinary least squares: no slack);
* an inequality row gets a free slack ``s_i`` with ``lo_i <= M_i x - s_i <= hi_i`` and
  contributes ``w s_i^2``; at the optimum ``s_i`` is its violation (2.2).

In the QP form ``1/2 y'Hy + g'y`` with ``y = (z, s)``: ``H = 2 diag(Mz_E' W Mz_E, W_I)``,
``g = (2 Mz_E' W (M_E x* - b), 0)``.  The objective value plus the constant
``sum w (M_E x* - b)^2`` is the level objective ``sum_t w_t ||v_t||^2``.

The hard constraints are the retained rows and bounds of the feasible set.  A backend that
needs a positive definite Hessian gets the proximal term ``eps/2 |z - c|^2`` when the ``z``
block is singular.  Every answer that is not exact by construction is polished on its active
set against the *unregularised* QP (:mod:`.polish`); while the polished point is not
certified optimal, the proximal centre ``c`` moves to it and the QP is solved again
(proximal-point iterations converge to an exact optimum; the polish usually certifies the
first one).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.hierarchy import Activation, ActiveSet, Hierarchy, Status
from ..core.task import violation
from .backends.base import Backend, Bits
from .feasible_set import NO_ORIGIN, FeasibleSet, Origins, tighten_bounds
from .polish import polish
from .qp import EQUALITY, LOWER, QP, QPResult, UPPER
from .tolerances import Tolerances

_EMPTY = np.zeros(0)
_CODES = {Activation.LOWER: LOWER, Activation.UPPER: UPPER, Activation.EQUALITY: EQUALITY, Activation.INACTIVE: 0}


@dataclass
class LevelRows:
    M: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    w: np.ndarray
    origins: Origins  # index of each row in the hierarchy's stacked rows


@dataclass
class LevelOutcome:
    x: np.ndarray | None
    status: Status
    iterations: int
    backend_time_s: float
    certified: bool  # the answer carries a KKT certificate (or is exact by construction)
    message: str = ""  # why it failed, or why it is not certified
    widening: float = 0.0  # the relative widening of the retained rows the answer needed


class HessianCache:
    """A level's Hessian kept between solves, with its regularisation verdict: reused
    (the same object, which backends recognise) when the rows that make it, their weights
    and the slack count are the numbers of last time (the common case in a receding
    horizon, where only right-hand sides and bounds move)."""

    __slots__ = ("MzE", "WE", "WI", "H", "singular")

    def __init__(self) -> None:
        self.MzE = self.WE = self.WI = self.H = None
        self.singular: bool | None = None

    def get(self, MzE: np.ndarray, WE: np.ndarray, WI: np.ndarray) -> np.ndarray | None:
        if self.H is not None and self.MzE.matches(MzE) and self.WE.matches(WE) and self.WI.matches(WI):
            return self.H
        return None

    def put(self, MzE: np.ndarray, WE: np.ndarray, WI: np.ndarray, H: np.ndarray) -> None:
        self.MzE, self.WE, self.WI, self.H, self.singular = Bits(MzE), Bits(WE), Bits(WI), H, None


def level_hessian(MzE: np.ndarray, WE: np.ndarray, WI: np.ndarray, cache: HessianCache | None) -> np.ndarray:
    """``H = 2 diag(Mz_E' W Mz_E, W_I)`` (from ``cache`` when the numbers repeat)."""
    if cache is not None:
        H = cache.get(MzE, WE, WI)
        if H is not None:
            return H
    d, mi = MzE.shape[1], WI.size
    H = np.zeros((d + mi, d + mi))
    H[:d, :d] = 2.0 * (MzE.T * WE) @ MzE
    if mi:
        H[d:, d:] = np.diag(2.0 * WI)
    if cache is not None:
        cache.put(MzE, WE, WI, H)
    return H


def build_qp(rows: LevelRows, fs: FeasibleSet, live_tol: float, relax: float = 0.0,
             cache: HessianCache | None = None) -> tuple[QP, int, Origins, Origins, Origins]:
    """The QP of ``rows`` over ``fs`` (retained constraints widened by ``relax``, see
    :meth:`FeasibleSet.constraints`); ``cache``: where the level's Hessian is kept (its
    ``H`` is then never written: :attr:`QP.kept_H`)."""
    d = fs.dof
    Mz = fs.reduce(rows.M)
    r0 = rows.M @ fs.x
    eq = rows.lo == rows.hi
    if eq.all():  # least squares only (tracking levels): no slacks
        ineq = None
        mi = 0
        WE, MzE, bE, r0E = rows.w, Mz, rows.lo, r0
    else:
        # rows with no finite bound can never be violated: no slack for them
        ineq = ~eq & (np.isfinite(rows.lo) | np.isfinite(rows.hi))
        mi = int(np.count_nonzero(ineq))
        WE, MzE, bE, r0E = rows.w[eq], Mz[eq], rows.lo[eq], r0[eq]
    H = level_hessian(MzE, WE, rows.w[ineq] if mi else _EMPTY, cache)
    g = np.zeros(d + mi)
    g[:d] = 2.0 * MzE.T @ (WE * (r0E - bE))
    Cr, lr, ur, orig_r, lbz, ubz, lbo, ubo = fs.constraints(live_tol, relax)
    if mi == 0:
        return QP(H, g, Cr, lr, ur, lbz, ubz, cache is not None), d, orig_r, lbo, ubo
    C = np.zeros((mi + Cr.shape[0], d + mi))
    C[:mi, :d] = Mz[ineq]
    C[:mi, d:] = -np.eye(mi)
    C[mi:, :d] = Cr
    l = np.concatenate([rows.lo[ineq] - r0[ineq], lr])
    u = np.concatenate([rows.hi[ineq] - r0[ineq], ur])
    lb = np.concatenate([lbz, np.full(mi, -np.inf)])
    ub = np.concatenate([ubz, np.full(mi, np.inf)])
    origins = np.concatenate([rows.origins[ineq], orig_r])
    none = np.full(mi, NO_ORIGIN)
    return QP(H, g, C, l, u, lb, ub, cache is not None), d, origins, np.concatenate([lbo, none]), np.concatenate([ubo, none])


def build_feasibility_qp(rows: LevelRows, fs: FeasibleSet, live_tol: float) -> QP:
    """For a level of inequality rows only: the projection of ``x*`` onto the points where
    every row holds, ``min 1/2 |z|^2`` subject to the rows and the retained constraints.
    ``H = I``: well conditioned for every backend, and no slack variables.  With ``Z`` the
    identity, rows with one non-zero are bounds."""
    d = fs.dof
    Cr, lr, ur, _, lbz, ubz, lbo, ubo = fs.constraints(live_tol)
    bounded = np.isfinite(rows.lo) | np.isfinite(rows.hi)
    M, lo, hi = rows.M[bounded], rows.lo[bounded], rows.hi[bounded]
    origins = rows.origins[bounded]
    r0 = M @ fs.x
    general = np.ones(M.shape[0], dtype=bool)
    if fs.Z is None:  # rows with one non-zero are bounds on z = x - x*
        lbz, ubz, lbo, ubo = lbz.copy(), ubz.copy(), lbo.copy(), ubo.copy()  # (Z is I: the retained bounds)
        general = ~tighten_bounds(M, lo - r0, hi - r0, origins, lbz, ubz, lbo, ubo)
    Mz = fs.reduce(M[general])
    C = np.vstack([Mz, Cr])
    l = np.concatenate([lo[general] - r0[general], lr])
    u = np.concatenate([hi[general] - r0[general], ur])
    return QP(np.eye(d), np.zeros(d), C, l, u, lbz, ubz)


def _feasible_point(rows: LevelRows, fs: FeasibleSet, backend: Backend, slot: int, max_iter, time_limit, tol: Tolerances):
    """A point where every (inequality) row of the level holds exactly (``tol.rounding``)
    and the retained rows hold to ``tol.retained``, or ``None``."""
    qp = build_feasibility_qp(rows, fs, tol.live_row)
    if np.any(qp.lb > qp.ub):
        return None, 0, 0.0
    res = backend.solve(qp, slot=slot, max_iter=max_iter, time_limit=time_limit)
    if res.status != Status.OPTIMAL or res.y is None:
        return None, res.iterations, res.time_s
    x = fs.lift(res.y)
    r = rows.M @ x
    v = np.abs(violation(r, rows.lo, rows.hi))
    exact = np.all(v <= tol.rounding * (1.0 + np.abs(r))) \
        and qp.infeasibility(res.y) <= tol.retained * (1.0 + np.max(np.abs(res.y), initial=0.0))
    return (x if exact else None), res.iterations, res.time_s


def guess_codes(hierarchy: Hierarchy, guess: ActiveSet | np.ndarray | None) -> np.ndarray | None:
    """A per-task active-set guess as activation codes of the hierarchy's stacked rows (rows
    a task's guess does not cover are inactive; so are equality rows, whose guess is never
    used: they are always held).  A task's guess is a sequence of :class:`Activation` (or
    their strings), or an integer array of codes (:attr:`Solution.active_codes`).  The guess
    can also be one integer array of codes of all the stacked rows, levels in order
    (:attr:`Solution.stacked_codes`): it is taken as it is (codes outside ``-1..2``
    inactive; the codes of equality rows are never read)."""
    if guess is None:
        return None
    if isinstance(guess, np.ndarray):
        m = sum(level.stacked[1].size for level in hierarchy.levels)
        if guess.shape != (m,) or guess.dtype.kind not in "iu":
            raise ValueError(f"an active-set guess of stacked codes needs one integer per row ({m}), "
                             f"not an array of shape {guess.shape} and type {guess.dtype}")
        codes = guess.astype(np.int8, copy=False)
        if codes.size and (codes.min() < LOWER or codes.max() > EQUALITY):
            codes = np.where((codes < LOWER) | (codes > EQUALITY), 0, codes).astype(np.int8)
        return codes
    parts = []
    lookup = _CODES.__getitem__
    for level in hierarchy.levels:
        _, lo, hi, _ = level.stacked
        if np.array_equal(lo, hi):  # equality rows only
            parts.append(np.zeros(lo.size, dtype=np.int8))
            continue
        for e, rows in level.task_slices:
            m = rows.stop - rows.start
            acts = guess.get(e.task.name)
            if acts is None or len(acts) == 0:
                parts.append(np.zeros(m, dtype=np.int8))
                continue
            acts = acts[:m]
            if isinstance(acts, np.ndarray) and acts.dtype.kind in "iu":  # Solution.active_codes
                codes = acts.astype(np.int8)
                codes[(codes < LOWER) | (codes > EQUALITY)] = 0
                if codes.size < m:
                    codes = np.concatenate([codes, np.zeros(m - codes.size, dtype=np.int8)])
                parts.append(codes)
                continue
            try:
                codes = np.fromiter(map(lookup, acts), dtype=np.int8, count=len(acts))
            except (KeyError, TypeError):  # something else than an activation: inactive
                codes = np.array([_CODES.get(a, 0) if isinstance(a, str) else 0 for a in acts], dtype=np.int8)
            if codes.size < m:
                codes = np.concatenate([codes, np.zeros(m - codes.size, dtype=np.int8)])
            parts.append(codes)
    return np.concatenate(parts) if parts else np.zeros(0, dtype=np.int8)


def active_guess(origins: Origins, lb_origins: Origins, ub_origins: Origins, guess: np.ndarray | None):
    """Activation codes of a level QP's rows and bounds from the guessed codes of the rows
    they come from (see :func:`guess_codes`)."""
    if guess is None:
        return None

    def codes(o: Origins) -> np.ndarray:
        return np.where(o >= 0, guess[np.maximum(o, 0)], 0).astype(np.int8) if o.size else np.zeros(0, dtype=np.int8)

    lo, hi = codes(lb_origins) == LOWER, codes(ub_origins) == UPPER
    return codes(origins), np.where(lo, LOWER, np.where(hi, UPPER, 0)).astype(np.int8)


def _hard_rows(rows: LevelRows) -> bool:
    """Whether a level is inequality rows, besides equality rows that each fix one variable
    (the walking MPC's fixed footsteps beside its CoP rows in the DCM parametrisation): such
    equalities hold unless two fix one variable differently (then the feasibility QP fails and
    the slack formulation decides), so the level is tried as a feasibility problem first."""
    ineq = rows.lo < rows.hi
    if ineq.all():
        return True
    eq = rows.lo == rows.hi
    return bool(ineq.any() and np.all(ineq | eq) and np.all(np.count_nonzero(rows.M[eq], axis=1) == 1))


def needs_regularisation(H: np.ndarray, d: int, singular: float) -> bool:
    """Whether the ``z`` block of ``H`` is singular to rounding (a Cholesky pivot squared
    below ``singular`` times the largest diagonal).  Ill-conditioned but regular blocks — a weight of 1e-6
    beside one of 1e6 in a level — are solved as they are: regularising them would bias the
    small-weight directions by far more than rounding does."""
    if d == 0:
        return False
    scale = max(1.0, float(np.max(np.diag(H), initial=0.0)))
    try:
        L = np.linalg.cholesky(H[:d, :d])
    except np.linalg.LinAlgError:
        return True
    return float(np.min(np.diag(L))) ** 2 < singular * scale


#: Relative proximal weights tried in turn when a backend fails on a level.  The weight
#: starts tiny: on flat (zero-curvature) levels the regularised optimum is eps |z|^2 away
#: from the true one, proximal iterations converge only sublinearly there, and polishing
#: needs a close start; larger weights are for the QPs on which a dual active-set code
#: fails at a tiny weight (ill-conditioned).  The last rung also widens the retained rows
#: (``Tolerances.widening``), against degenerate vertices.
PROXIMAL_WEIGHTS = (1e-10, 1e-8, 1e-6, 1e-3, 1e-1)
PROXIMAL_ITERATIONS = 6


def attempts(tol: Tolerances, widen: bool = True) -> tuple[tuple[float, float], ...]:
    """The (widening, proximal weight) rungs of :func:`solve_level`; ``widen=False`` (method
    ``qp``: level 1 is never widened) leaves out the widened rung."""
    rungs = tuple((0.0, p) for p in PROXIMAL_WEIGHTS[:-1])
    return rungs + ((tol.widening, PROXIMAL_WEIGHTS[-1]),) if widen else rungs


#: The workspace slot of a level's feasibility QP is its level QP's plus this (the two have
#: other sizes: sharing a slot would set the backend up anew at every call).
FEASIBILITY_SLOT = 1000


def solve_level(
    rows: LevelRows,
    fs: FeasibleSet,
    backend: Backend,
    tol: Tolerances,
    *,
    slot: int,
    z0: np.ndarray | None = None,
    guess: np.ndarray | None = None,
    max_iter: int | None = None,
    time_limit: float | None = None,
    widen: bool = True,
    retry_on: tuple[Status, ...] = (Status.INFEASIBLE, Status.FAILED, Status.MAX_ITERATIONS),
    cache: HessianCache | None = None,
) -> LevelOutcome:
    """Solve the level QP and return the new point ``x = x* + Z z`` (not yet adopted).

    A level of inequality rows only (and rows fixing one variable each) is first tried as a
    feasibility problem (see :func:`build_feasibility_qp`); the slack formulation is used when
    its rows cannot all hold.
    When the backend reports the (feasible by construction) QP infeasible or fails, the
    level is solved again with a larger proximal weight and, last (unless ``widen`` is
    false), with the retained constraints widened by ``tol.widening`` (:func:`attempts`):
    the answer then keeps the higher levels optimal up to that widening, reported in
    :attr:`LevelOutcome.widening`.  ``retry_on``: the backend statuses that move to the next
    attempt (``max_iterations`` only when the cap is the backend's own, not the caller's).
    An answer whose polish finds no certificate is returned with ``certified`` false.
    ``cache``: the level's Hessian from the last solve, reused when its numbers repeat."""
    iterations, backend_time = 0, 0.0
    if fs.dof > 0 and _hard_rows(rows):
        # inequality rows only: if they can all hold, the optimum (zero) is any point where
        # they do; the nearest one is found without slacks and is exact by construction.  The
        # active-set guess (rows active at the previous *optimum*) is not passed: the nearest
        # feasible point of a projection has other active rows, and starting DAQP from those
        # costs iterations (Pepper's MPC: 3.4x)
        x, it, t = _feasible_point(rows, fs, backend, slot + FEASIBILITY_SLOT, max_iter, time_limit, tol)
        iterations, backend_time = iterations + it, backend_time + t
        if x is not None:
            return LevelOutcome(x, Status.OPTIMAL, iterations, backend_time, True)
    tried = set()
    res = None
    for attempt, (relax, prox) in enumerate(attempts(tol, widen)):
        qp, d, origins, lbo, ubo = build_qp(rows, fs, tol.live_row, relax, cache if attempt == 0 else None)
        # singular blocks are regularised for backends that need a PD Hessian; after a
        # failure, any block on any backend (ill-conditioning stalls interior-point codes too)
        if d == 0:
            regularise = False
        elif attempt > 0:
            regularise = True
        elif not backend.needs_pd:
            regularise = False
        elif cache is not None and cache.H is qp.H:
            if cache.singular is None:
                cache.singular = needs_regularisation(qp.H, d, tol.singular)
            regularise = cache.singular
        else:
            regularise = needs_regularisation(qp.H, d, tol.singular)
        key = (relax, prox if regularise else None)  # an unregularised QP ignores the proximal weight
        if key in tried:
            continue  # the same QP again
        tried.add(key)
        active = active_guess(origins, lbo, ubo, guess)
        y0 = None if z0 is None else np.concatenate([z0, np.zeros(qp.n - d)])
        best, certified = None, False
        if regularise:
            eps = prox * max(1.0, float(np.max(np.diag(qp.H), initial=0.0)))
            centre = np.zeros(d)
            diag = np.arange(d)
        for _ in range(PROXIMAL_ITERATIONS if regularise else 1):
            solved_qp = qp
            if regularise:
                H, g = qp.H.copy(), qp.g.copy()
                H[diag, diag] += eps
                g[:d] -= eps * centre
                solved_qp = QP(H, g, qp.C, qp.l, qp.u, qp.lb, qp.ub)
            res: QPResult = backend.solve(solved_qp, slot=slot, y0=y0, active=active, max_iter=max_iter,
                                          time_limit=time_limit)
            iterations += res.iterations
            backend_time += res.time_s
            if res.status != Status.OPTIMAL or res.y is None:
                break
            y = res.y
            if backend.exact and not regularise and qp.infeasibility(y) <= tol.rounding * (1.0 + np.max(np.abs(y), initial=0.0)):
                best, certified = y, True  # an active-set vertex; one outside the rows by more than
                break  # rounding (DAQP accepts 1e-6) is polished like any other answer
            yp, certified = polish(qp, y, tol, res.duals)
            best = yp if yp is not None else y
            if certified:
                break
            centre, y0, active = best[:d], best, None
        if best is not None:
            note = "" if certified else (f"no KKT certificate after {PROXIMAL_ITERATIONS if regularise else 1} "
                                         f"{backend.name} solve(s) and polishing; the best point found is kept")
            return LevelOutcome(fs.lift(best[:d]), Status.OPTIMAL, iterations, backend_time, certified, note, relax)
        if res.status not in retry_on or (res.status == Status.MAX_ITERATIONS and max_iter is not None):
            break  # a backend's own iteration cap is numerical trouble; the user's is a decision
    return LevelOutcome(None, res.status, iterations, backend_time, False, res.message)
