"""Solvers of hierarchies: methods ``lexicographic`` (default) and ``qp`` over a backend."""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..core.hierarchy import ActiveSet, Hierarchy, Solution
from .backends import BACKEND_NAMES, available_backends, backend_name_error, make_backend
from .backends.base import Backend
from .lexicographic import Workspace, solve_lexicographic
from .tolerances import DEFAULT_TOLERANCES, Tolerances
from .two_level_qp import solve_two_level_qp

METHODS = {"lexicographic": solve_lexicographic, "qp": solve_two_level_qp}


class Solver:
    """A method and a backend object; keep one across the steps of an MPC loop so that the
    backend's workspaces are reused (and warm started) instead of set up anew.

    ``backend``: a name (see :func:`make_backend`; ``options`` go to the cvxpy and qpsolvers
    backends) or a backend object.  ``tolerances``: what the answers are certified to."""

    def __init__(self, method: str = "lexicographic", backend: str | Backend = "daqp", *,
                 tolerances: Tolerances = DEFAULT_TOLERANCES, options: dict | None = None) -> None:
        if method not in METHODS:
            raise ValueError(f"unknown method {method!r} (choose from {', '.join(METHODS)})")
        self.method = method
        self.tolerances = tolerances
        self.backend = make_backend(backend, tolerances, options) if isinstance(backend, str) else backend
        self.workspace = Workspace()  # the levels' Hessians and patterns, reused while their numbers repeat

    def solve(
        self,
        hierarchy: Hierarchy,
        *,
        guess=None,
        active_set_guess: ActiveSet | np.ndarray | Callable[[], ActiveSet | np.ndarray | None] | None = None,
        max_iterations: int | None = None,
        time_limit: float | None = None,
    ) -> Solution:
        """Solve ``hierarchy``: ``guess`` a solution guess (chi), ``active_set_guess`` as
        returned in :attr:`Solution.active_set` or :attr:`Solution.active_codes`, or the codes of
        all the stacked rows (:attr:`Solution.stacked_codes`), or a function of no arguments
        returning one of these: a guess offered, called only when the solve uses it (a two-level
        hierarchy solved as one QP by a backend that keeps its working sets, DAQP, starts from
        the one kept for the same Hessian instead, as it does when a given guess finds one),
        ``time_limit`` in seconds."""
        return METHODS[self.method](hierarchy, self.backend, guess=guess, active_set_guess=active_set_guess,
                                    max_iterations=max_iterations, time_limit=time_limit, tol=self.tolerances,
                                    workspace=self.workspace)


def solve(hierarchy: Hierarchy, method: str = "lexicographic", backend: str | Backend = "daqp", **options) -> Solution:
    """Solve ``hierarchy`` once (see :meth:`Solver.solve` for the options)."""
    return Solver(method, backend).solve(hierarchy, **options)


__all__ = ["BACKEND_NAMES", "DEFAULT_TOLERANCES", "METHODS", "Solver", "Tolerances", "available_backends",
           "backend_name_error", "make_backend", "solve"]
