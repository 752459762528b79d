"""hmt: hierarchical least-squares control of robots (the successor of Humoto).

The Python API in one import::

    from humoto_cli import Hierarchy, Task, Solver, load_problem

The names are imported when first used (PEP 562), so that ``hmt --help`` and the command's
start-up import none of the numerical stack.
"""

from __future__ import annotations

import importlib

from ._version import __version__

#: public name -> the module that defines it
_EXPORTS = {
    "Activation": "core.hierarchy", "Hierarchy": "core.hierarchy", "Solution": "core.hierarchy", "Status": "core.hierarchy",
    "BoundType": "core.task", "Level": "core.task", "Sparsity": "core.task", "Task": "core.task", "WeightedTask": "core.task",
    "Solver": "solvers", "solve": "solvers", "load_problem": "spec", "problem_from_text": "spec",
}

__all__ = sorted(_EXPORTS) + ["__version__"]


def __getattr__(name: str):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
