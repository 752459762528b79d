"""hmt: hierarchical least-squares control of robots (the successor of Humoto).

The Python API in one import::

    from humoto_cli import Hierarchy, Task, Solver, load_problem
"""

from .core.hierarchy import Activation, Hierarchy, Solution, Status
from .core.task import BoundType, Level, Sparsity, Task, WeightedTask
from .solvers import Solver, solve
from ._version import __version__
from .spec import load_problem, problem_from_text

__all__ = ["Activation", "BoundType", "Hierarchy", "Level", "Solution", "Solver", "Sparsity", "Status", "Task",
           "WeightedTask", "load_problem", "problem_from_text", "solve"]
