"""The kept factor's checks and hints (:mod:`humoto_cli.solvers.backends.kept_working_set`,
:mod:`humoto_cli.solvers.backends.kept_factor_backend`) against the computations they stand
for: the stationarity verdict from the lower scale ``max(|H y| + |g|)`` is the verdict of
the full scale ``max(|H| |y| + |g|)``, at its boundary too."""

import math

import numpy as np
import pytest

from humoto_cli.solvers.backends.kept_working_set import stationary
from humoto_cli.solvers.qp import QP
from humoto_cli.solvers.tolerances import DEFAULT_TOLERANCES


def full_verdict(qp, y, residual, tol):
    """The stationarity test as written in full: refused when ``max |residual|`` exceeds
    ``rounding (1 + max(|H| |y| + |g|)) sqrt(n)``."""
    scale = float((np.abs(qp.H) @ np.abs(y) + np.abs(qp.g)).max())
    return not (np.abs(residual).max() > tol.rounding * (1.0 + scale) * np.sqrt(max(qp.n, 1)))


@pytest.mark.parametrize("seed", range(6))
def test_the_stationarity_verdict_is_the_full_scales(seed):
    """Residuals around the full scale's tolerance (and exactly at it, one ulp either side):
    with ``H`` of mixed signs (``|H y|`` well below ``|H| |y|``, the lower scale's test then
    inconclusive) and of one sign (the two scales equal to rounding)."""
    rng = np.random.default_rng(seed)
    tol = DEFAULT_TOLERANCES
    n = 30
    for signs in ("mixed", "positive"):
        B = rng.standard_normal((n + 3, n))
        H = B.T @ B if signs == "mixed" else np.abs(B.T @ B)
        y, g = rng.standard_normal(n), rng.standard_normal(n)
        if signs == "positive":
            y, g = np.abs(y), np.abs(g)
        qp = QP(H, g, np.zeros((0, n)), np.zeros(0), np.zeros(0), np.full(n, -np.inf), np.full(n, np.inf))
        Hy = H @ y
        limit = tol.rounding * (1.0 + float((np.abs(H) @ np.abs(y) + np.abs(g)).max())) * math.sqrt(n)
        for worst in [limit * f for f in (0.01, 0.5, 0.9, 0.999, 1.001, 1.1, 2.0, 100.0)] \
                + [limit, np.nextafter(limit, 0.0), np.nextafter(limit, np.inf)]:
            residual = rng.uniform(-1.0, 1.0, n) * worst
            residual[rng.integers(n)] = worst * rng.choice([-1.0, 1.0])
            assert stationary(qp, y, Hy, residual, tol) == full_verdict(qp, y, residual, tol), (signs, worst / limit)

