"""Where a control step's time goes: cProfile over closed-loop runs written to an MCAP log,
each phase's cumulative time per step (issue 13 asks for this breakdown before optimising).

Phases (indented: part of the phase above): form (preview, condensed model), the hierarchy
(the model's expressions the tasks use, the tasks' numbers written into the rows compiled for
the step's structure; the rest of the phase is compiling a new structure), hot start, solve
(level QPs: the DAQP wrapper, the polish; the answer: its certificate and
``Solution.evaluate``), record, the monitor, advance, and the sinks (the summary; the MCAP
log: the messages' parts taken at the step and the messages made from them with the batch, the Foxglove scene, JSON, MCAP writes;
``benchmarks/bench_log.py`` times them without the profiler).  The profiler slows Python
code more than C calls: the shares are what to read; the first line gives the step time of
the same run without the profiler.
Run: ``OPENBLAS_NUM_THREADS=1 PYTHONPATH=. python benchmarks/profile_step.py [scenario ...]``.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import tempfile
from pathlib import Path

import numpy as np

from closed_loop import per_step_minima
from humoto_cli.families import load_scenario
from humoto_cli.paths import specs_dir
from humoto_cli.sim.run import BATCH, McapSink, Summary, simulate
from humoto_cli.solvers.hot_start import Candidate

# (label, depth, [(path suffix, function name) or a function])
PHASES = [
    ("form", 0, [("/model.py", "form")]),
    ("preview", 1, [("walking/preview_horizon.py", "__call__"), ("pepper/motion_plan.py", "horizon")]),
    ("condensed model (condensing, model expressions)", 1, [("walking_mpc.py", "form_step"), ("walking/dcm.py", "form_dcm_step"),
                                                           ("two_point_mass.py", "form_step")]),
    ("hierarchy (tasks on the expressions)", 0, [("spec/program.py", "hierarchy")]),
    ("expressions (the model's, for the tasks)", 1, [("spec/structure.py", "leaves")]),
    ("tasks (the numbers into the compiled rows)", 1, [("spec/structure.py", "rows")]),
    ("hot start (shift, remember)", 0, [("mpc/shift.py", "guesses"), ("mpc/shift.py", "remember")]),
    ("solve", 0, [("solvers/__init__.py", "solve")]),
    ("one QP from cached pieces (_fast_one_qp)", 1, [("solvers/lexicographic.py", "_fast_one_qp")]),
    ("hot-start candidate and its certificate", 1, [Candidate.__init__, Candidate.certify]),
    ("DAQP's hierarchical mode (cold-start active set)", 1, [("solvers/hot_start.py", "hierarchical_guess")]),
    ("level QPs (solve_level)", 1, [("solvers/level_qp.py", "solve_level")]),
    ("DAQP wrapper (backend.solve, every call)", 2, [("backends/daqp_backend.py", "solve")]),
    ("polish (the KKT certificate)", 2, [("solvers/polish.py", "polish")]),
    ("the answer (certificate, Solution.evaluate, warnings)", 1, [("solvers/certificate.py", "finish")]),
    ("Solution.evaluate (violations, active set)", 2, [("core/hierarchy.py", "evaluate")]),
    ("record", 0, [("/model.py", "record")]),
    ("monitor (fell, diverged)", 0, [("sim/monitor.py", "step")]),
    ("advance", 0, [("/model.py", "advance")]),
    ("summary sink", 0, [Summary.step]),
    (f"MCAP sink (its steps; every {BATCH}th encodes and writes the last {BATCH})", 0, [McapSink.step]),
    ("the messages' parts taken at the step (objectives included)", 1, [("/messages.py", "state_parts"), ("/messages.py", "preview_parts")]),
    ("the messages made from them with the batch", 1, [("/messages.py", "state_from"), ("/messages.py", "preview_from")]),
    ("Foxglove scene (templates)", 1, [(f"families/{f}/foxglove.py", "encode") for f in ("walking", "pepper", "linear")]),
    ("JSON (orjson)", 1, [("log/mcap_log.py", "json_bytes")]),
    ("MCAP writes", 1, [("log/mcap_log.py", "write_all")]),
]


def _matches(key: tuple, rule) -> bool:
    filename, line, name = key
    if callable(rule):
        code = rule.__code__
        return (filename, line, name) == (code.co_filename, code.co_firstlineno, code.co_name)
    suffix, function = rule
    if suffix == "~":  # a built-in: its name contains the word (Cython's daqp is invisible)
        return filename == "~" and function in name
    return filename.endswith(suffix) and name == function


def breakdown(stats: pstats.Stats, steps: int) -> list[tuple[str, int, float]]:
    """Each phase's cumulative time per step (seconds)."""
    table = stats.stats  # key -> (primitive calls, calls, own time, cumulative time, callers)
    return [(label, depth, sum(v[3] for k, v in table.items() if any(_matches(k, r) for r in rules)) / steps)
            for label, depth, rules in PHASES]


def profile(name: str, runs: int) -> None:
    scenario = load_scenario(specs_dir() / f"{name}.yaml")
    plain, backend = (float(np.median(t)) for t in per_step_minima(scenario, 3))
    with tempfile.TemporaryDirectory() as tmp:
        simulate(scenario, output=Path(tmp) / "warm.mcap")
        profiler = cProfile.Profile()
        steps = 0
        for k in range(runs):
            profiler.enable()
            steps += simulate(scenario, output=Path(tmp) / f"{k}.mcap").steps
            profiler.disable()
    stats = pstats.Stats(profiler)
    loop = sum(v[3] for k, v in stats.stats.items() if k[0].endswith("sim/loop.py") and k[2] == "run") / steps
    phases = breakdown(stats, steps)
    step = sum(t for label, depth, t in phases if depth == 0 and "sink" not in label)
    scale = plain / step
    print(f"\n{name}: {steps // runs} steps x {runs} runs.  Without the profiler: step {plain * 1e6:.0f} µs, "
          f"DAQP's calls in it {backend * 1e6:.0f} µs (medians of per-step minima; cProfile cannot see inside "
          f"the Cython daqp module).  Under the profiler, per step (scaled: times {scale:.2f}, the step's "
          f"unprofiled / profiled ratio):\n")
    print("| phase | µs per step, profiled | scaled | share of the loop |\n|---|---|---|---|")
    print(f"| the loop, sinks included | {loop * 1e6:.0f} | {loop * scale * 1e6:.0f} | 100 % |")
    for label, depth, t in phases:
        if t > 0:
            print(f"| {'&nbsp;' * 4 * depth}{label} | {t * 1e6:.0f} | {t * scale * 1e6:.0f} | {100 * t / loop:.0f} % |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", default=["wpg04/walk_forward", "pepper/s_curve"])
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
    for name in args.scenarios:
        profile(name, args.runs)


if __name__ == "__main__":
    main()
