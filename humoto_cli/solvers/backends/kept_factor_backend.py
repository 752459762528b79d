"""DAQP on the least-distance form of a QP whose Cholesky factor hmt keeps and updates itself:
for a receding horizon whose Hessian changes only in its trailing rows and columns at every
step (WPG v.04 in the DCM parametrisation, :mod:`humoto_cli.families.walking.dcm`: the
footsteps' columns, last in ``[D; P]``, change with the footstep pattern in the horizon, the
DCM's do not).  The lexicographic method's one-QP shortcut hands it the large one-QP
hierarchies with general rows when the backend is DAQP
(:meth:`humoto_cli.solvers.lexicographic.Workspace.kept_factor`); it is not a backend name of
its own (answers are DAQP's).

DAQP itself works on the least-distance problem (LDP) of its QP: with ``H = Rᵀ R`` (``R``
upper triangular) and ``v = R y``, ::

    min 1/2 yᵀ H y + gᵀ y  s.t.  l <= C y <= u,  lb <= y <= ub
    =   min 1/2 vᵀ v + hᵀ v  s.t.  l <= (C R⁻¹) v <= u,  lb_i <= (R⁻¹)_i v <= ub_i

with ``h = R⁻ᵀ g``: the bound of variable ``i`` is the row ``i`` of ``R⁻¹``.  Given a Hessian
not in its workspaces, DAQP factorises it and multiplies every row by ``R⁻¹``,
``O(n³ + m n²)`` in plain loops: ~1 ms at ``n`` = 144 (N = 64), at every step.  Here the
factor is kept per slot (:class:`Factor`) and, when the new ``H`` shares its leading
``k x k`` block with the last one, only its trailing part is computed anew
(``H = [[H₁₁, H₁₂], [H₂₁, H₂₂]]``, ``R₁₁`` and ``R₁₁⁻¹`` kept)::

    R₁₂ = R₁₁⁻ᵀ H₁₂,   R₂₂ = chol(H₂₂ - R₁₂ᵀ R₁₂),
    R⁻¹ = [[R₁₁⁻¹, -R₁₁⁻¹ R₁₂ R₂₂⁻¹], [0, R₂₂⁻¹]]

(computed as ``T = H₁₁⁻¹ H₁₂ = R₁₁⁻¹ R₁₂`` with ``H₁₁⁻¹ = R₁₁⁻¹ R₁₁⁻ᵀ`` kept with the block,
``R₁₂ᵀ R₁₂ = H₁₂ᵀ T`` and R⁻¹'s trailing columns ``[-T R₂₂⁻¹; R₂₂⁻¹] = [T; -I] (-R₂₂⁻¹)``
as one product: one product of the size of ``H₁₂`` by the leading block per update; ``R₁₂``
itself only when ``R`` is read)

and ``C R⁻¹ = [C₁ R₁₁⁻¹, C₁ (R⁻¹)₁₂ + C₂ R₂₂⁻¹]``, whose first block is kept while ``C₁``
(the rows' first ``k`` columns) repeats (the leading block of the inverse of an upper
triangular matrix is the inverse of its leading block: a smaller ``k`` only slices it).
``R⁻¹`` is kept explicitly, as DAQP keeps its own.  The LDP (Hessian ``I``) goes to a
:class:`.daqp_backend.DaqpBackend` of its own, which for ``H = I`` neither factorises nor
transforms (its workspace per shape is updated in place and warm started as for any QP),
and ``y = R⁻¹ v``.

The shared block is found by comparing the two Hessians (``O(k n)``), or taken from what the
new one's maker knows (:attr:`.QP.shares`, a :class:`.qp.SharedBlock`: the one-QP shortcut's
least-squares level made from the last step's by recomputing the changed columns,
:class:`.lexicographic._Squares`) when it names the factor's Hessian by identity (both kept
arrays, never written).  A factor that took a block so (``Factor.on_hint``) is not trusted
beyond its answers: both routes below certify stationarity on the QP itself (a wrong block
gives the optimum of another Hessian, refused), and a failed update goes to DAQP on the QP.

The answer is DAQP's on the same QP to rounding (the same algorithm on the same LDP; only who
computes ``R`` differs).  DAQP stops when the rows hold to its own tolerance in ``v``, which
``R⁻¹`` can magnify for an ill-conditioned ``H``: an answer ``y`` outside a row or bound by
more than ``Tolerances.rounding (1 + max |y|)`` is replaced by DAQP's on the QP itself (the
base class's workspaces), so that this backend is exact wherever DAQP is; so is one of a
factor taken on a hint that is not stationary for the QP itself (``H y + g + [I; C]ᵀ λ = 0``
with the LDP's multipliers, the working set's test: :func:`.kept_working_set.stationary`;
the factor is then dropped).  A Hessian that is not positive definite fails (as DAQP fails:
``non-convex``).

Before the LDP, with the factor updated, the QP is solved on a guessed working set: the
caller's codes, else the final working set of this backend's last own answer in the slot
(a receding horizon's next step mostly keeps it; when the variables are fewer or more, its
bounds are mapped as a receding horizon's trailing variables move, the earliest leaving at
the front and new ones entering at the back, :meth:`.kept_working_set.WorkingSet.resized`:
WPG v.04 at N = 64, every step after the slot's first two, the footsteps leaving included),
by one KKT solve through ``R⁻¹`` (:func:`.kept_working_set.answer`,
``O(|W| n²)`` against the LDP's ``O(m n²)`` rows and DAQP's pass over them).  Its answer is
taken only when the KKT conditions are checked to hold on it (rows and bounds, the working
rows at their targets, the multipliers' signs, stationarity), i.e. when it is the QP's
unique optimum, the point DAQP returns to rounding; otherwise the LDP decides as above.
"""

from __future__ import annotations

import time
import weakref
from collections import OrderedDict
from functools import lru_cache

import numpy as np

from ...core.hierarchy import Status
from ..qp import QP, QPResult, SharedBlock
from ..tolerances import DEFAULT_TOLERANCES
from .base import fingerprint
from .daqp_backend import HESSIANS_PER_SLOT, DaqpBackend
from .kept_working_set import WorkingSet, answer, codes_of, stationary

@lru_cache(maxsize=64)
def _identity(n: int) -> np.ndarray:
    """The LDP's Hessian, one object per size, never written (DAQP recognises a kept ``H``;
    it takes only writable arrays)."""
    return np.eye(n)


@lru_cache(maxsize=64)
def _free(n: int) -> tuple[np.ndarray, np.ndarray]:
    """The LDP's void simple bounds (every bound is one of its rows), one pair per size."""
    return np.full(n, -np.inf), np.full(n, np.inf)


def _stationary(qp: QP, y: np.ndarray, lam: np.ndarray, bounded: np.ndarray, tol) -> bool:
    """Whether ``y`` with the LDP's multipliers ``lam`` (its void bounds, the bounds' rows
    ``bounded``, the rows) is stationary for ``qp`` itself (:func:`.kept_working_set.stationary`):
    ``H y + g + lam_bounds + Cᵀ lam_rows = 0``.  The LDP's answer is stationary for the QP of
    the factor's Hessian ``Rᵀ R`` (``v + h + Xᵀ lam = 0`` times ``Rᵀ``); its rows' values and
    multipliers are the QP's own, so this holds where ``Rᵀ R`` is ``H`` at ``y``."""
    n, nb = qp.n, bounded.size
    Hy = qp.H @ y
    residual = Hy + qp.g
    residual[bounded] += lam[n:n + nb]
    if qp.m:
        residual += lam[n + nb:] @ qp.C
    return stationary(qp, y, Hy, residual, tol)


#: the bordered matrix's last diagonal block ``c I``: it factorises when ``c > 1 / λ_min(S)``
_BORDER = 1e150


def _bordered(m: int) -> np.ndarray:
    """``[[·, -I], [-I, c I]]`` of ``2m x 2m`` (``c`` :data:`_BORDER`), ``S`` to be written
    into its leading block (only lower triangles are read)."""
    out = np.zeros((2 * m, 2 * m))
    out[m:, :m] = -np.eye(m)
    out[m:, m:] = _BORDER * np.eye(m)
    return out


def _factor_and_inverse(bordered: np.ndarray, m: int) -> tuple[np.ndarray, np.ndarray]:
    """``(L, -L⁻ᵀ)`` of ``S = L Lᵀ`` (``S`` the leading ``m x m`` block of ``bordered``: the
    update's ``R₂₂ᵀ`` and ``-R₂₂⁻¹``) from one Cholesky factorisation::

        [[S, -I], [-I, c I]] = [[L, 0], [-L⁻ᵀ, L_c]] [[L, 0], [-L⁻ᵀ, L_c]]ᵀ,   L_c L_cᵀ = c I - S⁻¹

    (a factor's first ``m`` columns depend on the first ``m`` columns of the matrix alone:
    ``L`` and ``-L⁻ᵀ`` are those of ``S`` and of ``-I``, to rounding), one LAPACK call where a
    factorisation and an inversion were two.  ``c I - S⁻¹`` is positive definite when ``c >
    1/λ_min(S)``; when it is not, ``S`` is factorised and ``L`` inverted apart.  Raises
    ``numpy.linalg.LinAlgError`` when ``S`` is not positive definite."""
    try:
        L = np.linalg.cholesky(bordered)
    except np.linalg.LinAlgError:
        L = np.linalg.cholesky(bordered[:m, :m])
        return L, -np.linalg.inv(L.T)
    return L[:m, :m], L[m:, :m]


class Factor:
    """The upper Cholesky factor ``R`` of a Hessian ``H = Rᵀ R``, its inverse, and the last
    rows transformed by it (``C₁ R₁₁⁻¹`` of their first ``k`` columns).  :meth:`update`
    makes it the factor of a new ``H`` from the leading block that the two share
    (:meth:`shared`).  Raises
    ``numpy.linalg.LinAlgError`` when ``H`` is not positive definite."""

    __slots__ = ("H", "_R", "Rinv", "k", "C1", "X1", "_R22", "_H11inv", "_bordered", "_stacked", "on_hint")

    def __init__(self, H: np.ndarray) -> None:
        self.H = H if not H.flags.writeable else H.copy()
        self._R = np.linalg.cholesky(H).T
        self.Rinv = np.linalg.inv(self._R)
        self.k = H.shape[0]  # the leading block kept by the last update
        self.C1 = self.X1 = None  # the rows' first k columns and C₁ R₁₁⁻¹ (k = X1's width)
        self._R22 = None  # R₂₂ᵀ of the last update while R's trailing columns are still to be made
        self._bordered = None  # [[S, -I], [-I, c I]] of the last update's size (see :func:`_factor_and_inverse`)
        self._stacked = None  # [T; -I] of the last update's sizes: R⁻¹'s trailing columns are [T; -I] (-R₂₂⁻¹)
        self._H11inv = None  # (k, H₁₁⁻¹ = R₁₁⁻¹ R₁₁⁻ᵀ) of the leading k x k block
        #: whether a block was taken on a :class:`.SharedBlock` since the factorisation (not
        #: compared: the answers through the factor are then checked for stationarity)
        self.on_hint = False

    @property
    def R(self) -> np.ndarray:
        """``R``; its blocks ``R₁₂ = R₁₁⁻ᵀ H₁₂`` and ``R₂₂`` of the last update written when
        first read (the solves read only ``R⁻¹``)."""
        if self._R22 is not None:
            k = self.k
            self._R[:k, k:] = self.Rinv[:k, :k].T @ self.H[:k, k:]
            self._R[k:, k:] = self._R22.T
            self._R22 = None
        return self._R

    def _inverse_11(self, k: int) -> np.ndarray:
        """``H₁₁⁻¹ = R₁₁⁻¹ R₁₁⁻ᵀ`` of the leading ``k x k`` block (kept while that block is)."""
        kept = self._H11inv
        if kept is None or kept[0] != k:
            R11inv = self.Rinv[:k, :k]
            kept = self._H11inv = (k, R11inv @ R11inv.T)
        return kept[1]

    def shared(self, H: np.ndarray, least: int, hint: SharedBlock | None = None) -> int:
        """The size ``k`` of a leading block ``H[:k, :k]`` equal to this factor's Hessian's:
        ``H.shape[0]`` when ``H`` is that Hessian, else the last update's ``k`` when that
        block is equal (one comparison of it, then of the rest), else the largest one within
        it; 0 when it is less than ``least`` (then only that block is compared).  ``hint``:
        what ``H``'s maker knows it shares (:attr:`.QP.shares`); when it names this factor's
        Hessian, its block (at most the last update's ``k``) is taken without comparing."""
        n, last = H.shape[0], self.H
        p = min(self.k, n, last.shape[0])
        known = None if hint is None or n != last.shape[0] else hint.block(last)
        if known is not None:
            known = min(known, p)
            if known < least:
                return 0
            self.on_hint = True
            return known
        if p >= least:
            if n == last.shape[0]:  # the first p rows at once (contiguous: twice as fast as the block alone)
                top = H[:p] == last[:p]
                same = top[:, :p].all()
                if same and top[:, p:].all() and (H[p:] == last[p:]).all():
                    return n
            else:
                same = (H[:p, :p] == last[:p, :p]).all()
            if same:
                return p
        if n == last.shape[0] and np.array_equal(H, last):
            return n
        if least > p or not np.array_equal(H[:least, :least], last[:least, :least]):
            return 0
        rows, cols = np.nonzero(H[:p, :p] != last[:p, :p])
        return int(np.maximum(rows, cols).min())

    def update(self, H: np.ndarray, k: int) -> int:
        """Make this the factor of ``H``, which shares its leading ``k x k`` block with this
        factor's Hessian (:meth:`shared`); returns the size of the leading block kept for
        :meth:`rows` (``H.shape[0]`` when nothing was kept: every block is new, and so is
        the rows' cache).  A read-only ``H`` is kept by reference (its maker's, never
        written: :attr:`.QP.kept_H`), another one copied."""
        n = H.shape[0]
        same_size = n == self.H.shape[0]
        if k == n and same_size:
            return n
        if k == 0:
            self.__init__(H)
            return n
        if same_size:  # in place: the leading blocks stay (and the zeros below the diagonal)
            R, Rinv = self._R, self.Rinv
        else:
            R, Rinv = np.zeros((n, n)), np.zeros((n, n))
            R[:k, :k], Rinv[:k, :k] = self._R[:k, :k], self.Rinv[:k, :k]
        if not H.flags.writeable:
            self.H = H
        elif same_size and self.H.flags.writeable:
            np.copyto(self.H, H)
        else:
            self.H = H.copy()
        self._R22 = None
        if k < n:
            m = n - k
            stacked = self._stacked
            if stacked is None or stacked.shape != (n, m):
                stacked = self._stacked = np.vstack([np.zeros((k, m)), -np.eye(m)])
            T = stacked[:k]
            np.matmul(self._inverse_11(k), H[:k, k:], out=T)  # H₁₁⁻¹ H₁₂ = R₁₁⁻¹ R₁₂
            bordered = self._bordered
            if bordered is None or bordered.shape[0] != 2 * m:
                bordered = self._bordered = _bordered(m)
            np.subtract(H[k:, k:], H[:k, k:].T @ T, out=bordered[:m, :m])  # H₂₂ - R₁₂ᵀ R₁₂
            self._R22, minus_R22inv = _factor_and_inverse(bordered, m)
            np.matmul(stacked, minus_R22inv, out=Rinv[:, k:])  # [-T R₂₂⁻¹; R₂₂⁻¹]: [T; -I] (-R₂₂⁻¹)
        self._R, self.Rinv, self.k = R, Rinv, k
        if self.X1 is not None and self.X1.shape[1] > k:
            self.C1, self.X1 = self.C1[:, :k], self.X1[:, :k]
        return k

    def rows(self, C: np.ndarray, k: int) -> np.ndarray:
        """``C R⁻¹``, its first ``j <= k`` columns from the last call when ``C``'s are the same
        (``k`` from :meth:`update`: ``R``'s leading ``k x k`` block is the last one's)."""
        X1 = self.X1
        if X1 is not None and X1.shape[0] == C.shape[0] and X1.shape[1] <= k \
                and np.array_equal(self.C1, C[:, :X1.shape[1]]):
            j = X1.shape[1]
        else:
            j, X1 = k, C[:, :k] @ self.Rinv[:k, :k]
            self.C1, self.X1 = C[:, :k].copy(), X1
        if j == C.shape[1]:
            return X1
        return np.hstack([X1, C[:, :j] @ self.Rinv[:j, j:] + C[:, j:] @ self.Rinv[j:, j:]])


class KeptFactorBackend(DaqpBackend):
    """DAQP on the LDP of each QP whose Hessian is new to the slot, with the factor of ``H``
    kept per slot (see the module docstring).  To DAQP on the QP itself (the base class,
    whose workspace per Hessian keeps DAQP's own factor and transformed rows) go: the slot's
    first QP (whose factor is then kept), a Hessian seen among the slot's last :data:`HESSIANS_PER_SLOT` (a gait that repeats its footstep
    patterns: DAQP's workspace is then cheaper than the LDP's rows, transformed at every
    call), one that shares less than half of its leading block with the kept factor's (its
    update would cost about DAQP's factorisation), and a QP whose LDP answer is not exact.
    The others are solved first on the guessed working set (:meth:`_guess`), then, when its
    answer is not certified, on the LDP."""

    name = "daqp_kept_factor"

    def __init__(self, tolerances=DEFAULT_TOLERANCES) -> None:
        super().__init__(tolerances)
        self._ldp = DaqpBackend(tolerances)
        self._factors: dict[int, Factor] = {}
        self._seen: dict[int, OrderedDict[tuple, weakref.ref | None]] = {}  # per slot: the recent Hessians' keys
        #: per slot, the final working set of this backend's last own answer
        self._working: dict[int, WorkingSet] = {}

    def _repeats(self, H: np.ndarray, slot: int, kept: bool) -> bool:
        """Whether ``H`` is among the slot's recent Hessians (and else makes it the latest):
        a kept one (:attr:`.QP.kept_H`: its numbers never change) by its identity, another by
        its :func:`.base.fingerprint` alone (a collision sends the QP to DAQP itself, which
        compares the numbers: exact either way)."""
        seen = self._seen.get(slot)
        if seen is None:
            seen = self._seen[slot] = OrderedDict()
        key = ("kept", id(H)) if kept else (H.shape[0], fingerprint(H))
        known = seen.get(key, False)
        if known is not False and (known is None or known() is H):
            seen.move_to_end(key)
            return True
        seen[key] = weakref.ref(H) if kept else None  # (an id outlives its array: checked by the reference)
        if len(seen) > HESSIANS_PER_SLOT:
            seen.popitem(last=False)
        return False

    def _guess(self, slot: int, qp: QP, active, k: int) -> WorkingSet | None:
        """The working set to try first: the caller's codes, else the final one of this
        backend's last own answer in ``slot`` (its bounds mapped by
        :meth:`.WorkingSet.resized` when the variables are not as many, ``k`` the leading
        block kept), ``None`` when the rows are not as many."""
        if active is not None:
            rows, bounds = active
            if rows.size != qp.m:
                return None
            return WorkingSet.of_codes(rows, bounds if bounds.size == qp.n else np.zeros(qp.n, dtype=np.int8))
        kept = self._working.get(slot)
        if kept is None or kept.m != qp.m:
            return None
        return kept if kept.n == qp.n else kept.resized(qp.n, k)

    def solve(self, qp: QP, *, slot=0, y0=None, active=None, max_iter=None, time_limit=None) -> QPResult:
        n = qp.n
        H = qp.H
        repeated = self._repeats(H, slot, qp.kept_H)
        if qp.kept_H and H.flags.writeable:  # (read-only: the factor keeps it by reference, not a copy)
            H = H.view()
            H.flags.writeable = False
        factor = self._factors.get(slot)
        if factor is None:  # the slot's first QP: DAQP's, and the factor kept for the next ones
            try:
                self._factors[slot] = Factor(H)
            except np.linalg.LinAlgError:
                pass
        k = 0 if repeated or factor is None else factor.shared(H, (n + 1) // 2, qp.shares)
        if 2 * k < n:  # DAQP's own factor: kept in its workspace, made anew, or no costlier than an update
            return super().solve(qp, slot=slot, y0=y0, active=active, max_iter=max_iter, time_limit=time_limit)
        t0 = time.perf_counter()
        self._factors.pop(slot)
        try:
            k = factor.update(H, k)
        except np.linalg.LinAlgError:
            if factor.on_hint:  # (a block taken on a hint: DAQP on the QP itself decides)
                return super().solve(qp, slot=slot, y0=y0, active=active, max_iter=max_iter, time_limit=time_limit)
            return QPResult(None, Status.FAILED, 0, time.perf_counter() - t0,
                            "daqp_kept_factor: the Hessian is not positive definite (its Cholesky factorisation failed)")
        self._factors[slot] = factor
        Rinv = factor.Rinv
        guess = self._guess(slot, qp, active, k)
        found = None if guess is None else answer(qp, Rinv, guess, self.tolerances)
        if found is not None:  # one solve on the guessed working set, its KKT conditions checked
            self._working[slot] = found[2]
            return QPResult(found[0], Status.OPTIMAL, 1, time.perf_counter() - t0, multipliers=found[1],
                            infeasibility=found[3])
        self._working.pop(slot, None)
        bounded = np.flatnonzero((qp.lb > -np.inf) | (qp.ub < np.inf))
        X = factor.rows(qp.C, k)
        if bounded.size:  # the bounds' rows e_iᵀ R⁻¹
            X = np.vstack([Rinv[bounded], X])
        lb, ub = _free(n)
        ldp = QP(_identity(n), Rinv.T @ qp.g, X, np.concatenate([qp.lb[bounded], qp.l]),
                 np.concatenate([qp.ub[bounded], qp.u]), lb, ub, kept_H=True)
        codes = None if active is None else (np.concatenate([active[1][bounded], active[0]]), np.zeros(n, dtype=np.int8))
        v0 = None if y0 is None or active is not None else factor.R @ y0  # (DAQP starts from a guess without codes only)
        res = self._ldp.solve(ldp, slot=slot, y0=v0, active=codes, max_iter=max_iter, time_limit=time_limit)
        if res.y is None:
            return QPResult(None, res.status, res.iterations, time.perf_counter() - t0, res.message)
        y = Rinv @ res.y
        outside = qp.infeasibility(y)
        exact = outside <= self.tolerances.rounding * (1.0 + float(np.max(np.abs(y), initial=0.0)))
        lam = res.multipliers  # the LDP's rows: the void bounds, the bounds', the rows'
        if exact and factor.on_hint:  # (the factor's Hessian is H where it was compared: checked at y)
            exact = lam is not None and _stationary(qp, y, lam, bounded, self.tolerances)
            if not exact:
                self._factors.pop(slot)
        if exact and lam is not None:
            bound_codes = np.zeros(n, dtype=np.int8)
            bound_codes[bounded] = codes_of(lam[n:n + bounded.size])
            self._working[slot] = WorkingSet.of_codes(codes_of(lam[n + bounded.size:]), bound_codes)
        if not exact:
            # DAQP on the QP itself, with what is left of the caller's limits
            left = None if not time_limit else time_limit - (time.perf_counter() - t0)
            iters = None if not max_iter else max_iter - res.iterations
            if (left is not None and left <= 0.0) or (iters is not None and iters <= 0):
                status = Status.TIME_LIMIT if left is not None and left <= 0.0 else Status.MAX_ITERATIONS
                return QPResult(None, status, res.iterations, time.perf_counter() - t0,
                                "daqp_kept_factor: the caller's limit reached before DAQP on the QP itself")
            again = super().solve(qp, slot=slot, y0=y0, active=active, max_iter=iters, time_limit=left)
            return QPResult(again.y, again.status, res.iterations + again.iterations, time.perf_counter() - t0,
                            again.message)
        return QPResult(y, res.status, res.iterations, time.perf_counter() - t0, infeasibility=outside)
