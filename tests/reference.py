"""Independent references for lexicographic hierarchies (test code only).

Both are cascades over the full decision vector: nothing of hmt's null-space elimination,
relaxation or polishing is used, and each uses a different formulation and solver.

* ``cascade_bounds`` (cvxpy -> Clarabel): level k minimises ``sum w v^2`` subject to
  ``lo <= M_k x - v <= hi`` and, for every row of every earlier level, its value kept in
  ``[min(lo, r*) - delta, max(hi, r*) + delta]`` with ``r* = M x*`` of that level.
* ``cascade_slacks`` (PIQP native, Clarabel through cvxpy where PIQP fails): the violations of
  earlier levels stay variables, fixed to their optimal values ``v* = v(x*)``:
  ``lo <= M_j x - v_j <= hi, v_j = v_j*``.

In exact arithmetic both describe the set of points that keep each level optimal.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np
import piqp

from humoto_cli.core.hierarchy import Hierarchy


def _bounded_rows(level):
    """The level's rows without those that have no finite bound (they are never violated)."""
    M, lo, hi, w = level.stacked
    keep = np.isfinite(lo) | np.isfinite(hi)
    return M[keep], lo[keep], hi[keep], w[keep]


def cascade_bounds(h: Hierarchy) -> list[float]:
    """Reference A; an interior point method needs the pinned rows widened by some delta,
    tried from small to larger until Clarabel converges."""
    for delta in (1e-9, 1e-8, 1e-7):
        try:
            return _cascade_bounds(h, delta)
        except AssertionError:
            continue
    raise AssertionError("Clarabel failed at every delta")


def _cascade_bounds(h: Hierarchy, delta: float) -> list[float]:
    n = h.n
    fixed = []  # (M, lo, hi)
    values = []
    for level in h.levels:
        M, lo, hi, w = _bounded_rows(level)
        x = cp.Variable(n)
        v = cp.Variable(M.shape[0])
        cons = []
        fl, fu = np.isfinite(lo), np.isfinite(hi)
        if fl.any():
            cons.append(M[fl] @ x - v[fl] >= lo[fl])
        if fu.any():
            cons.append(M[fu] @ x - v[fu] <= hi[fu])
        for Mj, loj, hij in fixed:
            gl, gu = np.isfinite(loj), np.isfinite(hij)
            if gl.any():
                cons.append(Mj[gl] @ x >= loj[gl])
            if gu.any():
                cons.append(Mj[gu] @ x <= hij[gu])
        prob = cp.Problem(cp.Minimize(cp.sum(cp.multiply(w, cp.square(v)))), cons)
        for tol in (1e-11, 1e-10, 1e-9):  # Clarabel occasionally stalls at the tightest setting
            try:
                prob.solve(solver=cp.CLARABEL, tol_gap_abs=tol, tol_gap_rel=tol, tol_feas=tol, max_iter=500)
            except cp.SolverError:
                continue
            if prob.status == cp.OPTIMAL:
                break
        assert prob.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE), prob.status
        xs = np.array(x.value)
        values.append(level.objective(xs))
        r = M @ xs
        d = delta * (1 + np.abs(r))
        fixed.append((M, np.minimum(lo, r) - d, np.maximum(hi, r) + d))
    return values


def cascade_slacks(h: Hierarchy) -> list[float]:
    """Reference B; the fixed violations are widened by delta only if the solver needs it."""
    for solve in (_solve_piqp, _solve_clarabel):
        for delta in (0.0, 1e-9, 1e-8):
            try:
                return _cascade_slacks(h, delta, solve)
            except AssertionError:
                continue
    raise AssertionError("PIQP and Clarabel failed at every delta")


def _solve_piqp(P, G, hl, hu, xl, xu):
    nv = P.shape[0]
    for tol in (1e-11, 1e-10, 1e-9):
        s = piqp.DenseSolver()
        st = s.settings
        st.eps_abs, st.eps_rel, st.eps_duality_gap_abs, st.eps_duality_gap_rel = tol, 0.0, tol, 0.0
        st.max_iter = 1000
        s.setup(P=np.asfortranarray(P), c=np.zeros(nv), A=np.zeros((0, nv), order="F"), b=np.zeros(0),
                G=np.asfortranarray(G), h_l=hl, h_u=hu, x_l=xl, x_u=xu)
        if s.solve() == piqp.PIQP_SOLVED:
            return np.array(s.result.x)
    raise AssertionError("PIQP did not converge")


def _solve_clarabel(P, G, hl, hu, xl, xu):
    y = cp.Variable(P.shape[0])
    cons = []
    for M, lo, hi in ((G, hl, hu), (np.eye(P.shape[0]), xl, xu)):
        fl, fu = np.isfinite(lo), np.isfinite(hi)
        if fl.any():
            cons.append(M[fl] @ y >= lo[fl])
        if fu.any():
            cons.append(M[fu] @ y <= hi[fu])
    prob = cp.Problem(cp.Minimize(0.5 * cp.quad_form(y, cp.psd_wrap(P))), cons)
    try:
        prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-11, tol_gap_rel=1e-11, tol_feas=1e-11, max_iter=500)
    except cp.SolverError:
        raise AssertionError("Clarabel failed") from None
    assert prob.status == cp.OPTIMAL, prob.status
    return np.array(y.value)


def _cascade_slacks(h: Hierarchy, delta: float, solve) -> list[float]:
    n = h.n
    blocks = []  # (M, lo, hi, v*)
    values = []
    for level in h.levels:
        M, lo, hi, w = _bounded_rows(level)
        allM = blocks + [(M, lo, hi, None)]
        mv = sum(b[0].shape[0] for b in allM)
        nv = n + mv
        P = np.zeros((nv, nv))
        off = n + mv - M.shape[0]
        P[off:, off:] = np.diag(2 * w)
        G = np.zeros((mv, nv))
        hl, hu = np.zeros(mv), np.zeros(mv)
        xl, xu = np.full(nv, -np.inf), np.full(nv, np.inf)
        row = 0
        for Mj, loj, hij, vj in allM:
            mj = Mj.shape[0]
            G[row:row + mj, :n] = Mj
            G[row:row + mj, n + row:n + row + mj] = -np.eye(mj)
            hl[row:row + mj], hu[row:row + mj] = loj, hij
            if vj is not None:
                xl[n + row:n + row + mj] = vj - delta * (1 + np.abs(vj))
                xu[n + row:n + row + mj] = vj + delta * (1 + np.abs(vj))
            row += mj
        xs = solve(P, G, hl, hu, xl, xu)[:n]
        values.append(level.objective(xs))
        r = M @ xs
        blocks.append((M, lo, hi, r - np.clip(r, lo, hi)))
    return values


def lexicographic_mismatch(f: list[float], ref: list[float], atol: float = 1e-6, rtol: float = 1e-5):
    """The first level (in priority order) where ``f`` and ``ref`` differ by more than
    ``atol + rtol*|ref|``, as ``(level, f, ref)``, or ``None`` when they agree."""
    for k, (a, b) in enumerate(zip(f, ref)):
        if abs(a - b) > atol + rtol * abs(b):
            return k, a, b
    return None
