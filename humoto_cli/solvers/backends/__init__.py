"""QP backends by name.  Each is imported only when asked for, so a missing optional
backend (quadprog is GPL and an extra) only matters to whoever selects it, and importing
the solvers imports neither cvxpy nor qpsolvers.

Names: the native backends (:data:`BACKEND_NAMES`), ``cvxpy`` or ``cvxpy:SOLVER`` (any
solver cvxpy knows, default ``CLARABEL``) and ``qpsolvers:NAME`` (any solver qpsolvers
knows).  Solver ``options`` are for the last two: passed to the library as they are.
"""

from __future__ import annotations

import importlib.util
from importlib import import_module

from ..tolerances import DEFAULT_TOLERANCES, Tolerances
from .base import Backend

_BACKENDS = {
    "daqp": ("daqp_backend", "DaqpBackend"),
    "proxsuite": ("proxsuite_backend", "ProxsuiteBackend"),
    "piqp": ("piqp_backend", "PiqpBackend"),
    "quadprog": ("quadprog_backend", "QuadprogBackend"),
    "clarabel": ("clarabel_backend", "ClarabelBackend"),
}
_LIBRARIES = {"cvxpy": ("cvxpy_backend", "CvxpyBackend"), "qpsolvers": ("qpsolvers_backend", "QpsolversBackend")}

BACKEND_NAMES = tuple(_BACKENDS)


def backend_name_error(name: str) -> str | None:
    """Why ``name`` is not a backend name (``None`` when it is one); checks the form only,
    whether the library and solver are installed is checked by :func:`make_backend`."""
    library, colon, solver = name.partition(":")
    if not colon and library in _BACKENDS or library == "cvxpy" and (solver or not colon):
        return None
    if library == "qpsolvers" and solver:
        return None
    return (f"unknown backend {name!r} (choose from {', '.join(BACKEND_NAMES)}, cvxpy, cvxpy:SOLVER "
            f"or qpsolvers:SOLVER)")


def make_backend(name: str, tolerances: Tolerances = DEFAULT_TOLERANCES, options: dict | None = None) -> Backend:
    """A new backend object by name.  Raises ``ValueError`` for a bad name or for options
    given to a native backend, ``ImportError`` when its package or solver is not installed."""
    error = backend_name_error(name)
    if error:
        raise ValueError(error)
    library, _, solver = name.partition(":")
    if library in _LIBRARIES:
        if importlib.util.find_spec(library) is None:
            raise ImportError(f"the {library} library is not installed")
        module, cls = _LIBRARIES[library]
        return getattr(import_module(f"{__package__}.{module}"), cls)(tolerances, solver or "CLARABEL", options)
    if options:
        raise ValueError(f"solver options are for the cvxpy and qpsolvers backends, not {name!r}")
    module, cls = _BACKENDS[name]
    return getattr(import_module(f"{__package__}.{module}"), cls)(tolerances)


def available_backends() -> list[str]:
    """The native backends that are installed, then ``cvxpy:SOLVER`` and
    ``qpsolvers:SOLVER`` for the solvers those libraries find (importing them)."""
    out = []
    for name in BACKEND_NAMES:
        try:
            make_backend(name)
        except ImportError:
            continue
        out.append(name)
    if importlib.util.find_spec("cvxpy") is not None:
        import cvxpy

        out += [f"cvxpy:{s}" for s in cvxpy.installed_solvers()]
    if importlib.util.find_spec("qpsolvers") is not None:
        import qpsolvers

        out += [f"qpsolvers:{s}" for s in sorted(qpsolvers.available_solvers)]
    return out
