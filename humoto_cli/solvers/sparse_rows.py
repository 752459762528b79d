"""Large sparse rows kept in compressed form with the read-only arrays they come from, for
the one-QP shortcut (:func:`.lexicographic._fast_one_qp`).

WPG v.04 in the DCM parametrisation at N = 64 (:mod:`humoto_cli.families.walking.dcm`) hands
the shortcut a level 1 of 144 x 144 with 4 % non-zeros (126 CoP-in-support rows of 2-9
non-zeros, and bounds) and a level 2 of 384 x 144 with 10 %: read-only objects of the
compiled structure (:mod:`.derived`), met again whenever the structure recurs, but another
one at every step of a run, so that a step reads them from beyond the core's caches.  A
read-only ``M`` of at least :data:`SPARSE_MIN_SIZE` entries with at most
:data:`SPARSE_MAX_DENSITY` of them non-zero is therefore kept in compressed sparse rows
(:class:`SparseRows`) and its products ``M x`` and ``M' v`` are taken from there: the same
sums as the dense products' but for the order of their additions (the same numbers to
rounding).  Smaller or denser matrices (N = 16's 96 x 36 at 16 %, Pepper's rows, new at every
step) keep the dense products.

For such a level 1 (:func:`general_rows`) what depends on ``M`` alone is kept with it
(:class:`GeneralRows`): the general rows the shortcut gives its backend, ``C = M[keep]``, as
one read-only array while ``keep`` repeats, and the verdict on the level's weights for a
read-only ``w``.  The rows the shortcut screens (a general row that changed but holds with a
margin is given as the backend's last one, :func:`.lexicographic._fast_one_qp`) are kept per
pair of read-only arrays (:func:`differing_rows`, :func:`screened_rows`): the same ``C``
after the same ``old`` with the same screened rows is the same read-only object (a run
repeated, a gait's structures met again), so a backend may recognise a repeated ``qp.C`` by
its identity.  A kept array is never written: screening copies it first.
"""

from __future__ import annotations

import weakref

import numpy as np
import scipy.sparse as sp

from .derived import ByIdentity, frozen
from .tolerances import weights_within

try:  # scipy's kernels behind ``csr @ x``, without its Python dispatch (~10 µs a step at N = 64)
    from scipy.sparse import _sparsetools
except ImportError:  # (a private module: without it, the public products)
    _sparsetools = None

#: a read-only matrix of at least this many entries ... (:func:`sparse_rows`)
SPARSE_MIN_SIZE = 8192
#: ... and at most this share of them non-zero is kept in compressed form (WPG v.04 at
#: N = 64: level 2 at 10 %, level 1 at 4 %)
SPARSE_MAX_DENSITY = 0.125


class SparseRows:
    """``M`` (``m x n``) as compressed sparse rows (scipy's CSR arrays: ``indptr``,
    ``indices``, ``data``, from the positions ``flat`` of its non-zeros in row-major order):
    ``M x`` and ``M' v`` as sums over the non-zeros only (``M' v`` from the same arrays read
    as the compressed columns of ``M'``: a second pass over memory the first one brought in)."""

    __slots__ = ("shape", "indptr", "indices", "data")

    def __init__(self, M: np.ndarray, flat: np.ndarray) -> None:
        m, n = self.shape = M.shape
        self.indptr = np.searchsorted(flat, np.arange(0, m * n + 1, n)).astype(np.int32)
        self.indices = (flat % n).astype(np.int32)
        self.data = M.ravel()[flat]

    def times(self, x: np.ndarray) -> np.ndarray:
        """``M x``."""
        m, n = self.shape
        if _sparsetools is None:
            return self._csr() @ x
        y = np.zeros(m)
        _sparsetools.csr_matvec(m, n, self.indptr, self.indices, self.data, np.asarray(x, dtype=float), y)
        return y

    def transposed_times(self, v: np.ndarray) -> np.ndarray:
        """``M' v``."""
        m, n = self.shape
        if _sparsetools is None:
            return self._csr().T @ v
        y = np.zeros(n)
        _sparsetools.csc_matvec(n, m, self.indptr, self.indices, self.data, np.asarray(v, dtype=float), y)
        return y

    def _csr(self) -> sp.csr_array:
        return sp.csr_array((self.data, self.indices, self.indptr), shape=self.shape)


_SPARSE = ByIdentity(256)


def sparse_rows(M: np.ndarray) -> SparseRows | None:
    """The compressed form of ``M`` when it is read-only (:func:`.derived.frozen`), has at
    least :data:`SPARSE_MIN_SIZE` entries and at most :data:`SPARSE_MAX_DENSITY` of them
    non-zero (kept with ``M``), else ``None`` (the dense products then)."""
    if M.size < SPARSE_MIN_SIZE:
        return None
    kept = _SPARSE.get((M,))
    if kept is None:
        if not frozen(M):
            return None
        flat = np.flatnonzero(np.ravel(M != 0))  # (of booleans: several times faster than of the numbers)
        kept = SparseRows(M, flat) if flat.size <= SPARSE_MAX_DENSITY * M.size else False
        _SPARSE.put((M,), kept)
    return kept or None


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
        (by value) repeats; a view of ``M`` when ``keep`` is a range (the DCM's CoP rows:
        no copy)."""
        last = self._keep
        if last is not keep and (last is None or last.shape != keep.shape or not np.array_equal(last, keep)):
            if keep.size and np.all(np.diff(keep) == 1):
                C = M[keep[0]:keep[-1] + 1]  # (read-only as M is)
            else:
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


_GENERAL = ByIdentity(256)


def general_rows(M: np.ndarray) -> GeneralRows | None:
    """What is kept with a level 1 ``M`` that :func:`sparse_rows` keeps in compressed form,
    else ``None``."""
    if M.size < SPARSE_MIN_SIZE:
        return None
    kept = _GENERAL.get((M,))
    if kept is None:
        sparse = sparse_rows(M)
        if sparse is None:
            return None
        kept = GeneralRows(sparse)
        _GENERAL.put((M,), kept)
    return kept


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
