"""A cold start's active-set guess by DAQP's hierarchical mode (humoto_cli/solvers/hot_start.py,
hierarchical_guess): its time is a backend's time, counted in the solution's backend_time_s."""

import time

import daqp
import numpy as np
import pytest

from humoto_cli.core.hierarchy import Status
from humoto_cli.solvers import Solver
from humoto_cli.solvers.hot_start import hierarchical_guess
from humoto_cli.solvers.lexicographic import _all_rows

from test_kkt_start import general, terminal_like

#: what the slowed DAQP adds to every solve (seconds)
DELAY = 0.02


class _SlowModel(daqp.Model):
    """DAQP whose solves take ``DELAY`` longer (sleeping first): a lower bound on what the
    guess's time must count, without timing the solver itself."""

    def solve(self, *args, **kwargs):
        time.sleep(DELAY)
        return super().solve(*args, **kwargs)


@pytest.mark.skipif(not hasattr(daqp.Model, "soft_weights"), reason="DAQP without its hierarchical mode")
def test_the_hierarchical_guess_counts_in_the_backend_time(monkeypatch):
    h = terminal_like(0)
    monkeypatch.setattr(daqp, "Model", _SlowModel)
    codes, seconds, iterations = hierarchical_guess(_all_rows(h), h.n)
    assert codes is not None and seconds >= DELAY and iterations > 0
    cold = Solver().solve(h)  # no guess: DAQP's hierarchical mode guesses the active set
    # the candidate certified, no level QP: the iterations are those of DAQP's hierarchical mode
    assert cold.status == Status.OPTIMAL and cold.iterations == iterations
    assert DELAY <= cold.backend_time_s <= cold.time_s
    monkeypatch.undo()
    np.testing.assert_allclose(cold.chi, general(h).chi, atol=1e-9)
