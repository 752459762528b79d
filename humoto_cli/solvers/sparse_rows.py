"""Level 1's general rows of the one-QP shortcut (:func:`.lexicographic._fast_one_qp`) kept
with a large sparse read-only level 1.

WPG v.04 in the DCM parametrisation at N = 64 (:mod:`humoto_cli.families.walking.dcm`) hands
the shortcut a level 1 of 144 x 144 with 4 % non-zeros (126 CoP-in-support rows of 2-9
non-zeros, and bounds): a read-only object of the compiled structure (:mod:`.derived`), met
again whenever the structure recurs, but another one at every step of a run, so that a step
reads it from beyond the core's caches.  For a read-only level 1 of at least
:data:`SPARSE_MIN_SIZE` entries with at most :data:`SPARSE_MAX_DENSITY` of them non-zero,
what depends on ``M`` alone is kept with it (:class:`GeneralRows`, :func:`general_rows`):

* its non-zeros row by row (:class:`SparseRows`), from which its row values ``M x`` are
  summed: the dense product's sums but for the order of their additions (the same numbers to
  rounding), without reading its zeros;
* the general rows the shortcut gives its backend, ``C = M[keep]``, as one read-only array
  while ``keep`` repeats;
* the verdict on the level's weights for a read-only ``w``.

The rows the shortcut screens (a general row that changed but holds with a margin is given
as the backend's last one) are kept per pair of read-only arrays (:func:`differing_rows`,
:func:`screened_rows`): the same ``C`` after the same ``old`` with the same screened rows is
the same read-only object (a run repeated, a gait's structures met again), so that the next
step's pair is recognised by identity too (no backend keys on ``qp.C``'s identity: DAQP's
workspace and the kept factor's rows compare its numbers).  The cost is memory: each pair
keeps a screened copy of ``C`` and each kept level its ``C`` (on the N = 64 long walk 28 pairs,
4.0 MB, and 30 levels, 4.7 MB; at most 64 of each, about 19 MB).  A kept array is never
written: screening copies it first.  Smaller or denser levels (N = 16's, Pepper's, whose rows
are new at every step) keep the shortcut's dense computations.

Level 2 keeps its dense products: its 384 x 144 at 10 % summed from its non-zeros by numpy
(gather, multiply, ``add.reduceat``) measured no faster than the dense gradient at N = 64
(again in round 8, with the column sums by a second compressed copy); scipy's CSR kernels
halve it, but importing ``scipy.sparse`` costs 0.13-0.17 s and 22 MB.  What cuts it is
reading less cold memory: the structures share their leading columns, so the gradient reads
one shared block and each structure's few own columns (:class:`.lexicographic._Squares`).
"""

from __future__ import annotations

import weakref

import numpy as np

from .derived import ByIdentity, frozen
from .tolerances import weights_within

#: a read-only level 1 of at least this many entries ... (:func:`general_rows`)
SPARSE_MIN_SIZE = 8192
#: ... and at most this share of them non-zero is kept in compressed form (WPG v.04 at
#: N = 64: 4 %; N = 16's and Pepper's levels are smaller)
SPARSE_MAX_DENSITY = 0.125


class SparseRows:
    """``M`` by its non-zeros, row by row (``data`` at columns ``cols``, row ``i``'s from
    ``starts[i]``): ``M x`` as each row's sum of ``M_ij x_j`` in the order of ``j``."""

    __slots__ = ("m", "data", "cols", "starts", "nonempty")

    def __init__(self, M: np.ndarray) -> None:
        self.m, n = M.shape
        flat = np.flatnonzero(np.ravel(M != 0))  # (of booleans: several times faster than of the numbers)
        rows, self.cols = np.divmod(flat, n)
        self.data = M.ravel()[flat]
        self.starts = np.flatnonzero(np.r_[True, rows[1:] != rows[:-1]]) if flat.size else flat
        self.nonempty = None if self.starts.size == self.m else rows[self.starts]  # (None: no row of zeros)

    def times(self, x: np.ndarray) -> np.ndarray:
        """``M x``."""
        if not self.starts.size:
            return np.zeros(self.m)
        sums = np.add.reduceat(self.data * x[self.cols], self.starts)
        if self.nonempty is None:
            return sums
        y = np.zeros(self.m)
        y[self.nonempty] = sums
        return y


class GeneralRows:
    """What is kept with a read-only level 1 ``M`` in compressed form (:attr:`sparse`): its
    general rows ``M[keep]`` for the last ``keep``, its weights' verdict for the last
    read-only weights (``M`` itself is not held: the entry goes with it, :mod:`.derived`)."""

    __slots__ = ("sparse", "_keep", "_C", "_w", "_ratio", "_ok")

    def __init__(self, sparse: SparseRows) -> None:
        self.sparse = sparse
        self._keep = self._C = None
        self._w: weakref.ref | None = None
        self._ratio, self._ok = 0.0, False

    def rows(self, M: np.ndarray, keep: np.ndarray) -> np.ndarray:
        """``M[keep]`` (``keep`` an index array), read-only: the same object while ``keep``
        (by value) repeats.  A copy, not a view of ``M`` (which would hold ``M``, and this
        entry with it, beyond ``M``'s own life)."""
        last = self._keep
        if last is not keep and (last is None or last.shape != keep.shape or not np.array_equal(last, keep)):
            C = M[keep]
            C.setflags(write=False)
            self._keep = keep if frozen(keep) else keep.copy()
            self._C = C
        return self._C

    def weights_within(self, M: np.ndarray, w: np.ndarray, ratio: float) -> bool:
        """:func:`.tolerances.weights_within` of the level (rows ``M``, weights ``w``), kept
        for the last read-only ``w`` and ``ratio``."""
        if self._w is not None and self._w() is w and ratio == self._ratio:
            return self._ok
        ok = weights_within([(M, w)], ratio)
        if frozen(w):
            self._w, self._ratio, self._ok = weakref.ref(w), ratio, ok
        return ok


#: the large sparse level 1s kept (each with its rows' non-zeros and its general rows, ~150 kB
#: at N = 64): 64, as the screened pairs (:data:`_PAIRS`), not the 256 structures a program
#: may keep: a gait's structures are fewer (30 on the N = 64 long walk), and 256 would let
#: these entries reach ~40 MB
_GENERAL = ByIdentity(64)


def general_rows(M: np.ndarray) -> GeneralRows | None:
    """What is kept with a level 1 ``M`` that is read-only (:func:`.derived.frozen`), has at
    least :data:`SPARSE_MIN_SIZE` entries and at most :data:`SPARSE_MAX_DENSITY` of them
    non-zero, else ``None`` (the dense computations then)."""
    if M.size < SPARSE_MIN_SIZE:
        return None
    kept = _GENERAL.get((M,))
    if kept is None:
        if not frozen(M):
            return None
        sparse = np.count_nonzero(M) <= SPARSE_MAX_DENSITY * M.size
        kept = GeneralRows(SparseRows(M)) if sparse else False  # (False: kept as not sparse)
        _GENERAL.put((M,), kept)
    return kept or None


class _Pair:
    """Which rows of ``C`` differ from ``old``'s, and ``C`` screened with ``old``'s rows at
    the last ``stale`` rows."""

    __slots__ = ("differ", "stale", "screened")

    def __init__(self, differ: np.ndarray) -> None:
        self.differ, self.stale, self.screened = differ, b"", None


#: pairs of read-only general rows: a screened C is as large as C itself (at N = 64 126 x 142,
#: 143 kB), so fewer pairs than structures are kept
_PAIRS = ByIdentity(64)


def _pair(C: np.ndarray, old: np.ndarray) -> _Pair | None:
    if C.flags.writeable or old.flags.writeable:  # (a caller's own rows: nothing kept, no look-up)
        return None
    pair = _PAIRS.get((C, old))
    if pair is None and frozen(C) and frozen(old):
        differ = (C != old).any(axis=1)
        differ.setflags(write=False)
        pair = _Pair(differ)
        _PAIRS.put((C, old), pair)
    return pair


def differing_rows(C: np.ndarray, old: np.ndarray) -> np.ndarray:
    """Which rows of ``C`` differ from those of ``old`` (of the same shape) in an entry:
    ``(C != old).any(axis=1)``, kept with the pair when both are read-only."""
    pair = _pair(C, old)
    return (C != old).any(axis=1) if pair is None else pair.differ


def screened_rows(C: np.ndarray, old: np.ndarray, stale: np.ndarray) -> np.ndarray:
    """``C`` with its ``stale`` rows (a boolean mask) taken from ``old``: ``C`` itself
    written when it is writeable (the caller's own array), else a read-only copy, kept with
    the pair for the last ``stale`` (by value) when both are read-only."""
    if C.flags.writeable:
        C[stale] = old[stale]
        return C
    pair = _pair(C, old)
    key = stale.tobytes()
    if pair is not None and pair.stale == key:
        return pair.screened
    S = C.copy()
    S[stale] = old[stale]
    S.setflags(write=False)
    if pair is not None:
        pair.stale, pair.screened = key, S
    return S
