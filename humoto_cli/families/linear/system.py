"""A linear system with named signals, and its exact discretisation.

The system is ``x(t + T) = A x(t) + B u(t)`` at the horizon's sampling interval ``T`` and
``x(t + T_s) = A_s x(t) + B_s u(t)`` at the control period ``T_s`` of the closed loop, with
outputs ``y = C x + D u``.  Named signals are slices of ``x``, ``u`` or ``y``.

A continuous system ``ẋ = A_c x + B_c u`` whose input is held constant over ``[0, T)`` (a
zero-order hold) is discretised exactly (manual Part I, 3.1) by the exponential of the
augmented matrix::

    exp([[A_c, B_c], [0, 0]] T) = [[A, B], [0, I]],   A = e^{A_c T},   B = ∫_0^T e^{A_c s} ds B_c
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


#: the kinds of signals, as the spec's ``model`` and the messages name them
KINDS = ("states", "controls", "outputs")


@dataclass(frozen=True)
class Signal:
    """Rows ``offset .. offset + size`` of its vector, named ``components`` (or unnamed)."""

    name: str
    offset: int
    size: int
    components: tuple[str, ...] = ()

    @property
    def rows(self) -> slice:
        return slice(self.offset, self.offset + self.size)


def signals(spec: dict[str, int | list[str]]) -> tuple[Signal, ...]:
    """The signals of a spec's ``name: size`` or ``name: [component, ...]`` in order."""
    out, offset = [], 0
    for name, value in spec.items():
        comps = tuple(value) if isinstance(value, list) else ()
        size = len(comps) if comps else int(value)
        out.append(Signal(name, offset, size, comps))
        offset += size
    return tuple(out)


def zoh(A_c: np.ndarray, B_c: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    """``A, B`` of ``ẋ = A_c x + B_c u`` sampled every ``T`` s with ``u`` held (see above)."""
    from scipy.linalg import expm

    n, m = B_c.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A_c, B_c
    E = expm(M * T)
    return E[:n, :n], E[:n, n:]


@dataclass(frozen=True)
class LinearSystem:
    states: tuple[Signal, ...]
    controls: tuple[Signal, ...]
    outputs: tuple[Signal, ...]
    A: np.ndarray  # (n, n) at T
    B: np.ndarray  # (n, m) at T
    A_s: np.ndarray  # (n, n) at T_s
    B_s: np.ndarray  # (n, m) at T_s
    C: np.ndarray  # (p, n)
    D: np.ndarray  # (p, m)

    @property
    def n(self) -> int:
        return self.A.shape[0]

    @property
    def m(self) -> int:
        return self.B.shape[1]

    @property
    def p(self) -> int:
        return self.C.shape[0]

    def output(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        return self.C @ x + self.D @ u

    def step(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The state one control period ``T_s`` later under ``u`` held."""
        return self.A_s @ x + self.B_s @ u


def split(values: np.ndarray, sigs: tuple[Signal, ...]) -> dict[str, list[float]]:
    """A vector (or the rows of a plan, ``(N, size)``) as name -> its signal's values."""
    v = np.asarray(values, dtype=float)
    return {s.name: v[..., s.rows].tolist() for s in sigs}
