"""Random hierarchies for property tests: 1-30 variables, 2-5 levels, equalities, one- and
two-sided inequalities, simple bounds on subsets (with and without gains), dense-on-segment
rows, infeasible (conflicting) levels, low-rank and duplicated rows, weights 1e-2..1e2."""

from __future__ import annotations

import numpy as np

from humoto_cli.core.hierarchy import Hierarchy
from humoto_cli.core.task import Task, WeightedTask, Level

KINDS = ("equality", "low_rank", "lower", "upper", "two_sided", "bounds", "gain_bounds", "segment", "conflict", "duplicate")


def _matrix(rng, m, n, rank=None):
    if rank is None:
        return rng.standard_normal((m, n))
    return rng.standard_normal((m, rank)) @ rng.standard_normal((rank, n)) / np.sqrt(rank)


def random_task(rng: np.random.Generator, name: str, n: int, kind: str) -> Task:
    m = int(rng.integers(1, max(2, min(n + 3, 12))))
    if kind == "equality":
        return Task.equality(name, _matrix(rng, m, n), rng.normal(0, 2, m))
    if kind == "low_rank":
        m = max(m, 2)
        return Task.equality(name, _matrix(rng, m, n, rank=int(rng.integers(1, max(2, min(m, n))))), rng.normal(0, 2, m))
    if kind in ("lower", "upper", "two_sided"):
        A = _matrix(rng, m, n)
        c = rng.normal(0, 2, m)
        width = rng.uniform(0, 3, m)
        lo = c - width if kind != "upper" else -np.inf
        hi = c + width if kind != "lower" else np.inf
        return Task(name, A, lo, hi)
    if kind in ("bounds", "gain_bounds"):
        idx = rng.choice(n, size=int(rng.integers(1, n + 1)), replace=False)
        c = rng.normal(0, 1.5, idx.size)
        w = rng.uniform(0, 2, idx.size)
        lo = np.where(rng.random(idx.size) < 0.2, -np.inf, c - w)
        hi = np.where(rng.random(idx.size) < 0.2, np.inf, c + w)
        gains = None if kind == "bounds" else rng.choice([-1, 1], idx.size) * rng.uniform(0.3, 3, idx.size)
        return Task.bounds(name, n, idx, lo, hi, gains)
    if kind == "segment":
        start = int(rng.integers(0, n))
        length = int(rng.integers(1, n - start + 1))
        A = np.zeros((m, n))
        A[:, start:start + length] = rng.standard_normal((m, length))
        if rng.random() < 0.5:
            return Task.equality(name, A, rng.normal(0, 2, m))
        c = rng.normal(0, 2, m)
        return Task(name, A, c - 0.5, c + 0.5)
    if kind == "conflict":  # rows that cannot hold together: a'x >= 1 and a'x <= -1, or two equalities
        a = rng.standard_normal((1, n))
        if rng.random() < 0.5:
            return Task(name, np.vstack([a, a]), [1.0, -np.inf], [np.inf, -1.0])  # the manual's 1 <= a'x <= -1 split
        return Task.equality(name, np.vstack([a, 2 * a]), [1.0, -3.0])
    if kind == "duplicate":  # redundant rows (the same row twice, consistent)
        A = _matrix(rng, m, n)
        A = np.vstack([A, A[:1]])
        b = rng.normal(0, 2, m)
        return Task.equality(name, A, np.concatenate([b, b[:1]]))
    raise ValueError(kind)


def random_hierarchy(seed: int, n_max: int = 30) -> Hierarchy:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, n_max + 1))
    levels = []
    for k in range(int(rng.integers(2, 6))):
        entries = []
        for t in range(int(rng.integers(1, 4))):
            kind = KINDS[int(rng.integers(len(KINDS)))]
            entries.append(WeightedTask(random_task(rng, f"l{k}t{t}_{kind}", n, kind), float(10 ** rng.uniform(-2, 2))))
        levels.append(Level(tuple(entries)))
    return Hierarchy({"x": n}, levels)
