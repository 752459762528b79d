"""What a solver derives from read-only arrays, kept with the arrays themselves.

A compiled structure (:mod:`humoto_cli.spec.structure`) hands every step of one structure
the same read-only objects for a level's rows ``M`` and weights ``w``.  What depends on
those numbers alone — the pattern of a level's bounds, a least-squares level's Hessian and
its verdicts — is then derived once per structure, not recognised anew at every step by
comparing the numbers: an array that is read-only down to the memory it views (every
array of its ``base`` chain has its ``writeable`` flag off, and the chain ends in an array
that owns its memory or in ``bytes``) cannot have changed (its maker would have to switch
the flag back on, which hmt never does), and a kept entry holds
a weak reference to each array, so it is dropped with the array and an ``id`` cannot be
reused for another one while the entry lives.  Writeable arrays are never kept here (the
callers compare their numbers, :class:`~.backends.base.Bits`).

The entries depend on the arrays' numbers (and the tolerances in the key) alone, but for
the last bits of a Hessian updated column by column from the previous step's
(:class:`~.lexicographic._Squares`): the solver that made it followed its own steps, and a
solver that finds it follows the same ones when it runs the same scenario again (a rerun
gives the same bits); another history could differ in the last bits of the sums' order,
no more.

What "read-only" cannot rule out: a writeable view of the memory taken before its owner's
flag was switched off.  hmt's own frozen arrays (:mod:`humoto_cli.spec.structure`) are fresh
results of ``vstack``/``concatenate``, frozen as they are made, so no such view exists; a
caller of :meth:`~humoto_cli.core.task.Level.stacked_rows` that keeps one must not write
through it.
"""

from __future__ import annotations

import weakref
from collections import OrderedDict
from typing import Any, Callable

import numpy as np


def frozen(a: np.ndarray) -> bool:
    """Whether nothing can write the numbers of ``a`` without switching a flag back on: ``a``
    and every array it views are read-only, down to memory of their own or ``bytes``."""
    while not a.flags.writeable:
        base = a.base
        if base is None or type(base) is bytes:
            return True
        if not isinstance(base, np.ndarray):
            return False
        a = base
    return False


class ByIdentity:
    """Values derived from read-only arrays, by the arrays' identity (at most ``size``, the
    least recently used dropped first, and each dropped with any of its arrays)."""

    __slots__ = ("size", "_entries")

    def __init__(self, size: int) -> None:
        self.size = size
        self._entries: OrderedDict[tuple, tuple[tuple, Any]] = OrderedDict()

    def get(self, arrays: tuple[np.ndarray, ...], extra: tuple = ()) -> Any:
        """The value kept for ``arrays`` (and the hashable ``extra``), or ``None``."""
        key = (*map(id, arrays), *extra)
        entry = self._entries.get(key)
        if entry is None:
            return None
        refs, value = entry
        for ref, a in zip(refs, arrays):
            if ref() is not a or not frozen(a):
                return None
        self._entries.move_to_end(key)  # the most recently used
        return value

    def derive(self, arrays: tuple[np.ndarray, ...], make: Callable[[], Any], extra: tuple = ()) -> Any:
        """The value for ``arrays``: the kept one, else ``make()`` (kept when every array is
        read-only)."""
        value = self.get(arrays, extra)
        if value is not None:
            return value
        value = make()
        if all(map(frozen, arrays)):
            self.put(arrays, value, extra)
        return value

    def put(self, arrays: tuple[np.ndarray, ...], value: Any, extra: tuple = ()) -> None:
        key = (*map(id, arrays), *extra)
        drop = self._drop_key(key)
        self._entries[key] = (tuple(weakref.ref(a, drop) for a in arrays), value)
        if len(self._entries) > self.size:
            self._entries.popitem(last=False)

    def _drop_key(self, key: tuple) -> Callable[[weakref.ref], None]:
        entries = weakref.ref(self._entries)  # (no cycle from the arrays' callbacks to the cache)

        def drop(_ref: weakref.ref) -> None:
            kept = entries()
            if kept is not None:
                kept.pop(key, None)

        return drop

    def __len__(self) -> int:
        return len(self._entries)
