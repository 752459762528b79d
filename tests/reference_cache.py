"""References computed once per test session (they are the slow part of the suite)."""

from functools import lru_cache

from random_hierarchies import random_hierarchy
from reference import cascade_bounds, cascade_slacks


def _cached(cascade):
    """``seed -> tuple of level objectives`` of ``cascade``, or ``None`` where it fails."""

    @lru_cache(maxsize=None)
    def values(seed: int) -> tuple[float, ...] | None:
        try:
            return tuple(cascade(random_hierarchy(seed)))
        except AssertionError:
            return None

    return values


reference_a = _cached(cascade_bounds)
reference_b = _cached(cascade_slacks)
