"""QP backends by name.  Each is imported only when asked for, so a missing optional
backend (quadprog is GPL and an extra) only matters to whoever selects it."""

from __future__ import annotations

from importlib import import_module

from .base import Backend

_BACKENDS = {
    "daqp": ("daqp_backend", "DaqpBackend"),
    "proxsuite": ("proxsuite_backend", "ProxsuiteBackend"),
    "piqp": ("piqp_backend", "PiqpBackend"),
    "quadprog": ("quadprog_backend", "QuadprogBackend"),
    "clarabel": ("clarabel_backend", "ClarabelBackend"),
}

BACKEND_NAMES = tuple(_BACKENDS)


def make_backend(name: str) -> Backend:
    """A new backend object by name (raises ``KeyError`` for an unknown name and
    ``ImportError`` when its package is not installed)."""
    module, cls = _BACKENDS[name]
    return getattr(import_module(f"{__package__}.{module}"), cls)()


def available_backends() -> list[str]:
    out = []
    for name in BACKEND_NAMES:
        try:
            make_backend(name)
        except ImportError:
            continue
        out.append(name)
    return out
