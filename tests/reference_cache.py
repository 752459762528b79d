"""References computed once per test session (they are the slow part of the suite)."""

from functools import lru_cache

from random_hierarchies import random_hierarchy
from reference import cascade_bounds, cascade_slacks


@lru_cache(maxsize=None)
def reference_b(seed: int) -> tuple[float, ...] | None:
    try:
        return tuple(cascade_slacks(random_hierarchy(seed)))
    except AssertionError:
        return None


@lru_cache(maxsize=None)
def reference_a(seed: int) -> tuple[float, ...] | None:
    try:
        return tuple(cascade_bounds(random_hierarchy(seed)))
    except AssertionError:
        return None
