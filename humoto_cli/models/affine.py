"""Affine expressions of the decision vector: ``value = M chi + m``.

Every quantity a walking spec names (CoM velocity over the horizon, the CoP in the world,
footsteps, ...) is one of these, formed anew at every control step.  ``rows`` groups tell how
the rows shift from one control step to the next (for hot starting): ``interval`` rows come
2 per sampling interval, ``step`` rows 2 per variable footstep, ``fixed`` rows do not shift.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Callable

import numpy as np


@dataclass(frozen=True)
class Affine:
    M: np.ndarray  # (rows, n)
    m: np.ndarray  # (rows,)
    rows: str = "fixed"  # "interval" | "step" | "fixed"

    @property
    def size(self) -> int:
        return self.M.shape[0]

    def value(self, chi: np.ndarray) -> np.ndarray:
        return self.M @ chi + self.m

    def __add__(self, other: Affine) -> Affine:
        if self.size != other.size:
            raise ValueError(f"cannot add expressions of {self.size} and {other.size} rows")
        return Affine(self.M + other.M, self.m + other.m, self.rows if self.rows == other.rows else "fixed")

    def __neg__(self) -> Affine:
        return Affine(-self.M, -self.m, self.rows)

    def __sub__(self, other: Affine) -> Affine:
        return self + (-other)

    def scale(self, k: float) -> Affine:
        return Affine(k * self.M, k * self.m, self.rows)

    def select(self, index) -> Affine:
        """Rows ``index`` (an int, a slice or an index array).  A selection has no row
        grouping any more (its hot-start guess is kept, not shifted)."""
        idx = np.arange(self.size)[index]
        idx = np.atleast_1d(idx)
        return Affine(self.M[idx], self.m[idx], "fixed")

    def axis(self, a: int) -> Affine:
        """The x (``a = 0``) or y (``a = 1``) rows of an expression made of [x, y] pairs."""
        if self.size % 2:
            raise ValueError("an axis selection needs an expression of [x, y] pairs")
        return Affine(self.M[a::2], self.m[a::2], "fixed")


class Expressions(Mapping):
    """The named expressions of a step, each formed when first asked for (a step's tasks use
    a few of them; logging the plan asks for the world CoP and footsteps)."""

    def __init__(self, factories: dict[str, Callable[[Expressions], Affine]]) -> None:
        self._factories = factories
        self._made: dict[str, Affine] = {}

    def __getitem__(self, name: str) -> Affine:
        if name not in self._made:
            self._made[name] = self._factories[name](self)
        return self._made[name]

    def __contains__(self, name) -> bool:
        return name in self._factories

    def __iter__(self):
        return iter(self._factories)

    def __len__(self) -> int:
        return len(self._factories)
