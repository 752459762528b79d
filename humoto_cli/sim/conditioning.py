"""How well conditioned the problems of a controller are, per model variant (a family's
:attr:`~humoto_cli.families.base.Family.variants`, Pepper's versions), over a scenario's
closed loop (``hmt analyze``): the numbers behind the manual's rejection of Pepper's versions
2 and 3 (Part III 1.8, 1.9).

For every control step of a run:

* ``hessian``: the condition number of the objective level's Hessian
  ``H = Mᵀ W M`` (``M`` the stacked rows of the last level, gains applied, ``W`` the
  weights), computed as ``(σ_max / σ_min)²`` of ``W^½ M`` (the singular values of ``M`` are
  accurate to ``ε σ_max``; forming ``H`` first would lose half the digits);
* ``constraints``: ``σ_max / σ_min`` of the stacked rows of the other levels (simple bounds
  included), the constraint matrix the backends factorise.

A condition number ``κ`` of ``H`` near ``1/ε ≈ 4.5e15`` means that the objective cannot
distinguish directions in the variables at working precision: two solvers (or two
formulations) may return points whose objectives agree to ``ε κ`` relative, and whose
trajectories need not agree at all.
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from ..core.hierarchy import Hierarchy, Status
from .loop import Callback, run


def _sigma_ratio(M: np.ndarray) -> float:
    s = np.linalg.svd(M, compute_uv=False)
    if s.size == 0 or s[0] == 0:
        return 1.0
    return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


def condition_numbers(hierarchy: Hierarchy) -> tuple[float, float]:
    """``κ(H)`` of the last level's objective and ``κ`` of the other levels' rows."""
    M, _, _, w = hierarchy.levels[-1].stacked
    kappa_h = _sigma_ratio(np.sqrt(w)[:, None] * M) ** 2
    rows = [lv.stacked[0] for lv in hierarchy.levels[:-1]]
    kappa_c = _sigma_ratio(np.vstack(rows)) if rows else 1.0
    return kappa_h, kappa_c


@dataclass
class VersionReport:
    version: str
    status: str
    steps: int
    hessian: list[float] = field(default_factory=list)
    constraints: list[float] = field(default_factory=list)
    solve_s: list[float] = field(default_factory=list)
    trajectory: np.ndarray | None = None  # (steps, k): the family's positions (Pepper: base x, y, body x, y)
    deviation: float | None = None  # max |trajectory - reference| (m)

    def to_json(self) -> dict:
        med = lambda v: statistics.median(v) if v else None  # noqa: E731
        return {"version": self.version, "status": self.status, "steps": self.steps,
                "hessian_condition": {"median": med(self.hessian), "max": max(self.hessian, default=None)},
                "constraint_condition": {"median": med(self.constraints), "max": max(self.constraints, default=None)},
                "max_deviation_m": self.deviation, "solve_median_s": med(self.solve_s)}


def analyze(scenario: str | Path, versions: list[str], reference: str, overrides: list[str] | None = None,
            on_version: Callable[[str], None] | None = None) -> list[VersionReport]:
    """Run ``scenario`` once per variant (the family's variant key, e.g.
    ``controller.model.version``), record the condition numbers of every step and the largest
    distance of the family's positions from those of the ``reference`` variant's run;
    ``on_version(v)`` is called before each run (progress)."""
    from ..families import load_scenario, with_variants

    key = with_variants(Path(scenario), list(overrides or []))[0].variants[0]
    reports = {}
    for v in dict.fromkeys([reference] + list(versions)):
        if on_version is not None:
            on_version(v)
        s = load_scenario(scenario, list(overrides or []) + [f"{key}={v}"])
        rep = VersionReport(v, Status.OPTIMAL.value, 0)
        traj = []

        def record(rec, rep=rep, traj=traj) -> None:
            kh, kc = condition_numbers(rec.hierarchy)
            rep.hessian.append(kh)
            rep.constraints.append(kc)
            rep.solve_s.append(rec.solution.backend_time_s)
            if rec.solution.status is Status.OPTIMAL:
                traj.append(s.family.trajectory(rec))

        outcome = run(s, [Callback(record)])
        rep.status, rep.steps = outcome.status.value, outcome.steps
        rep.trajectory = np.array(traj)
        reports[v] = rep
    ref = reports[reference].trajectory
    for rep in reports.values():
        n = min(len(ref), len(rep.trajectory))
        rep.deviation = float(np.abs(rep.trajectory[:n] - ref[:n]).max()) if n else None
    return [reports[v] for v in versions]
