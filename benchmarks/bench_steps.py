"""hmt's control step side by side with its baselines, all measured in this run (issue 13).

1. Control steps: hmt's step (form + hierarchy + hot start + solve + record + advance) and
   the backend calls inside it, vs raw DAQP on exactly the QPs hmt gave its backend in that
   run (one persistent ``daqp.Model`` per workspace slot: ``update`` + ``solve``), on
   ``wpg04/walk_forward`` (its lexicographic method, and method ``qp``),
   ``wpg04/terminal_constraint_3_levels`` and ``pepper/s_curve``.
2. The walk vs the original C++ Humoto (``/work/shared/anchors/humoto-cpp/run.sh``, when g++,
   Eigen and Boost are present: said so when not) and vs the same MPC in cvxpy (DPP
   parameters, Clarabel; :mod:`cvxpy_walk`).
3. The 74-step walk loop as ``hmt simulate`` runs it: without a log, with the MCAP log, with
   the log as written before issue 13, and the MCAP sink's step inside the loop
   (:mod:`bench_log`).
4. General hierarchies (2-5 levels, 40-120 variables, :mod:`hierarchies`): hmt cold (a new
   solver) and hot (the same solver, started from its own answer and active set) vs DAQP's
   hierarchical mode (cold: a new workspace; hot: the workspace again).
5. BLAS threads: the walk's step and the general hierarchies with 2 BLAS threads vs 1.
6. Long horizons: the walk at N = 16 ... 64 (:mod:`bench_horizon`), step medians, their ratio
   to N = 16 and the steps certified.
7. Start-up: ``hmt --help`` and the quick start's simulate as whole processes against
   ``python -c pass`` (:mod:`bench_startup`).
8. Hot starts of one-QP steps: the walks and Pepper with the backend starting from the
   working set it kept for the same Hessian (what hmt does), with the shifted active set of
   the previous answer forced as the guess at every step, and with no hot start.

Last, a table of issue 13's targets with what this run measured of each.

Times per control step are, per step, the minimum over ``--repeat`` runs, then the median over
the steps (the C++ harness reports the same statistic); single solves are minima over repeats.
Ratios compare numbers of this run only.  Run (BLAS pinned, as the loop does):
``OPENBLAS_NUM_THREADS=1 PYTHONPATH=. python benchmarks/bench_steps.py [--repeat 5] [--no-cpp]``.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import tempfile
import time
from contextlib import contextmanager, nullcontext
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

import bench_horizon
import bench_log
import bench_startup
from capture import RawDaqp, capture
from closed_loop import per_step_minima, step_times
from cvxpy_walk import CvxpyWalk
from hierarchies import SHAPES, DaqpHierarchy, whole_body
from humoto_cli.families import load_scenario
from humoto_cli.paths import specs_dir
from humoto_cli.sim.run import BATCH
from humoto_cli.solvers import Solver
from humoto_cli.solvers.backends.daqp_backend import DaqpBackend

SCENARIOS = {  # label: (scenario, overrides)
    "wpg04/walk_forward": ("wpg04/walk_forward", []),
    "wpg04/walk_forward, method qp": ("wpg04/walk_forward", ["controller.solver.method=qp"]),
    "wpg04/terminal_constraint_3_levels": ("wpg04/terminal_constraint_3_levels", []),
    "pepper/s_curve": ("pepper/s_curve", []),
}
CPP = Path("/work/shared/anchors/humoto-cpp/run.sh")


class Targets:
    """Issue 13's targets and what this run measured of them (printed last)."""

    GOALS = {  # what: (unit, at most)
        "wpg04/walk_forward step": ("µs", 150),
        "wpg04/walk_forward step / C++ Humoto's": ("x", 4),
        "wpg04/terminal_constraint_3_levels step": ("µs", 300),
        "pepper/s_curve step": ("µs", 250),
        "74-step walk loop with its log": ("ms", 25),
        "a step's log (the MCAP sink's step in the loop)": ("µs", 50),
        "88-variable 5-level hierarchy, cold": ("ms", 3),
        "88-variable 5-level hierarchy, hot": ("ms", 0.5),
        "88-variable 5-level hierarchy, cold / hot": ("x, at least", 5),
        "N = 64 walking step": ("ms", 1),
        "N = 64 steps not certified": ("steps", 0),
        "N = 64 step / N = 16 step": ("x", 4),
        "hmt --help, wall": ("s", 0.3),
        "hmt simulate wpg04/walk_forward -o x.mcap, wall": ("s", 0.6),
    }

    def __init__(self) -> None:
        self.values: dict[str, float] = {}

    def measured(self, what: str, value: float) -> None:
        if what in self.GOALS:
            self.values[what] = value

    def print(self) -> None:
        print("\n## Issue 13's targets in this run\n")
        print("| what | measured | target | met |\n|---|---|---|---|")
        for what, (unit, goal) in self.GOALS.items():
            if what not in self.values:
                print(f"| {what} | not measured | {goal:g} {unit} | |")
                continue
            v = self.values[what]
            met = v >= goal if unit.endswith("at least") else v <= goal
            print(f"| {what} | {v:.3g} | {goal:g} {unit} | {'yes' if met else 'no'} |")


TARGETS = Targets()
US = 1e6


def load(name: str, overrides: list[str]):
    return load_scenario(specs_dir() / f"{name}.yaml", overrides)


def minimum(fn, repeat: int) -> float:
    """The fastest of ``repeat`` calls (after one warm-up), in seconds."""
    fn()
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def step_median(per_run: list[list[float]]) -> float:
    """Per step the minimum over runs, then the median over steps."""
    return float(np.median(np.min(np.array(per_run), axis=0)))


def control_steps(repeat: int) -> dict:
    print("## 1. Control steps: hmt vs raw DAQP on the QPs hmt solved (µs per step)\n")
    print("| scenario | steps | hmt step | backend inside hmt | raw DAQP, same QPs | distinct H | step / raw DAQP |")
    print("|---|---|---|---|---|---|---|")
    out, worst = {}, 0.0
    for name, (spec, overrides) in SCENARIOS.items():
        scenario = load(spec, overrides)
        steps, backend = per_step_minima(scenario, repeat)
        records, qps = capture(scenario)
        raw = RawDaqp(qps)
        passes = [raw.run() for _ in range(repeat + 1)]
        t_raw = step_median([times for times, _ in passes[1:]])
        worst = max(worst, max(dx for _, dx in passes))
        t_step = float(np.median(steps))
        out[name] = (scenario, records, t_step)
        TARGETS.measured(name + " step", t_step * US)
        qps_solved = t_raw * US >= 1.0  # else (nearly) every step was a certified hot start: no QP
        print(f"| {name} | {len(records)} | {t_step * US:.0f} | {np.median(backend) * US:.0f} | {t_raw * US:.1f} "
              f"| {raw.distinct_hessians()} | {f'{t_step / t_raw:.0f}x' if qps_solved else '– (no QP on most steps)'} |")
    print(f"\nraw DAQP's answers vs those hmt's backend returned on the same QPs: largest difference {worst:.1e}")
    return out


def cpp_walk(repeats: int) -> dict[str, float] | None:
    """The C++ original's per-phase step medians (µs), or None without a compiler/Eigen."""
    if not CPP.exists() or shutil.which("g++") is None or not Path("/usr/include/eigen3").is_dir() \
            or not Path("/usr/include/boost").is_dir():
        return None
    text = subprocess.run([str(CPP), str(repeats)], capture_output=True, text=True, check=True).stdout
    return {m[1].strip(): float(m[2]) for m in re.finditer(r"^\s+(\w[^:]*): median ([\d.]+)", text, re.M)}


def walk_baselines(walk, repeat: int) -> None:
    scenario, records, t_hmt = walk
    print("\n## 2. The walk (wpg04/walk_forward) vs the C++ original and cvxpy (µs per step)\n")
    cpp = cpp_walk(20)
    cvx = CvxpyWalk()
    dx = max(float(np.max(np.abs(cvx.solve(r.hierarchy)[0] - r.solution.chi))) for r in records)  # compiles
    per_run = [[cvx.solve(r.hierarchy)[1] for r in records] for _ in range(max(repeat // 2, 1))]
    t_cvx = step_median(per_run)
    print("| implementation | step | of which solve | vs hmt |")
    print("|---|---|---|---|")
    print(f"| hmt (lexicographic, DAQP) | {t_hmt * US:.0f} | | 1 |")
    if cpp is None:
        print("| C++ Humoto (QuadProg++) | not run: needs g++, libeigen3-dev, libboost-dev | | |")
    else:
        print(f"| C++ Humoto (QuadProg++) | {cpp['step (all)']:.1f} | {cpp['solve (QuadProg++)']:.1f} "
              f"| {cpp['step (all)'] / US / t_hmt:.3f} (hmt {t_hmt * US / cpp['step (all)']:.2f}x slower) |")
        TARGETS.measured("wpg04/walk_forward step / C++ Humoto's", t_hmt * US / cpp['step (all)'])
        print(f"|   C++ phases | update (preview + condensing) {cpp['update (preview+condense)']:.1f}, "
              f"form {cpp['form (tasks -> QP)']:.1f}, advance {cpp['advance']:.1f} | | |")
    print(f"| cvxpy DPP + Clarabel (parameters + solve) | {t_cvx * US:.0f} | | {t_cvx / t_hmt:.1f} |")
    print(f"\ncvxpy: {len(cvx.problems)} problem sizes compiled in {cvx.compile_s * 1e3:.0f} ms (first solves, "
          f"not counted above); largest |x_cvxpy - x_hmt| over the steps {dx:.1e}")


def walk_loop(walk, repeat: int) -> None:
    scenario, records, _ = walk
    print("\n## 3. The 74-step walk loop as `hmt simulate` runs it (`bench_log.loop_times`: minima over runs in turn)\n")
    with tempfile.TemporaryDirectory() as tmp:
        bare, logged, before, sink, sink_before = bench_log.loop_times(scenario, repeat, Path(tmp))
    steps = len(records)
    print("| loop | run (ms) | per step (µs) |\n|---|---|---|")
    print(f"| without a log | {bare * 1e3:.1f} | {bare / steps * US:.0f} |")
    print(f"| with the MCAP log | {logged * 1e3:.1f} | {logged / steps * US:.0f} |")
    print(f"| with the log as written before issue 13 (`tests/log_reference.py`) | {before * 1e3:.1f} | {before / steps * US:.0f} |")
    print(f"| the MCAP sink's step inside the loop (mean; every {BATCH}th encodes the last {BATCH}) | | {sink * US:.1f} "
          f"(before: {sink_before * US:.1f}) |")
    print(f"| the log's share of the loop (its opening and closing included) | {(logged - bare) * 1e3:.1f} "
          f"| {(logged - bare) / steps * US:.0f} |")
    TARGETS.measured("74-step walk loop with its log", logged * 1e3)
    TARGETS.measured("a step's log (the MCAP sink's step in the loop)", sink * US)


def general(repeat: int) -> None:
    print("\n## 4. General hierarchies: hmt vs DAQP's hierarchical mode (µs per solve)\n")
    print("| n | levels | rows | hmt cold | hmt hot | hot / cold | DAQP hier cold | DAQP hier hot "
          "| hmt / DAQP cold | hmt / DAQP hot | lexdiff |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for n, sizes in SHAPES:
        h = whole_body(n, sizes)
        cold = minimum(lambda: Solver("lexicographic", "daqp").solve(h), repeat)
        solver = Solver("lexicographic", "daqp")
        first = solver.solve(h)
        hot = minimum(lambda: solver.solve(h, guess=first.chi, active_set_guess=first.active_set), repeat)
        d = DaqpHierarchy(h)
        d_cold = minimum(d.cold, repeat)
        d_hot = minimum(d.hot, repeat)
        rows = "+".join(str(s) for s in (n,) + sizes)
        if (n, len(sizes) + 1) == (88, 5):
            TARGETS.measured("88-variable 5-level hierarchy, cold", cold * 1e3)
            TARGETS.measured("88-variable 5-level hierarchy, hot", hot * 1e3)
            TARGETS.measured("88-variable 5-level hierarchy, cold / hot", cold / hot)
        print(f"| {n} | {len(sizes) + 1} | {rows} | {cold * US:.0f} | {hot * US:.0f} | {hot / cold:.2f} | {d_cold * US:.0f} "
              f"| {d_hot * US:.0f} | {cold / d_cold:.1f} | {hot / d_hot:.1f} | {lexdiff(h, first.chi, d.cold())} |")
    print("\nlexdiff: the first level whose objective differs by more than 1e-6 (relative) between hmt's "
          "and DAQP's answers, and the sign of DAQP's difference (+: DAQP worse); '=' none")


def lexdiff(h, x_hmt: np.ndarray, x_daqp: np.ndarray | None) -> str:
    if x_daqp is None:
        return "DAQP failed"
    for k, level in enumerate(h.levels):
        a, b = level.objective(x_hmt), level.objective(x_daqp)
        if abs(b - a) > 1e-6 * (1.0 + abs(a)):
            return f"level {k + 1}: {(b - a) / (1.0 + abs(a)):+.1e}"
    return "="


def blas(walk, repeat: int) -> None:
    print("\n## 5. BLAS threads: 2 vs 1 (µs)\n")
    scenario = walk[0]
    h = whole_body(*SHAPES[2])
    rows = []
    for threads in (1, 2):
        os.environ["HMT_BLAS_THREADS"] = str(threads)  # the loop's own limit
        with threadpool_limits(threads, user_api="blas"):
            steps, _ = per_step_minima(scenario, repeat)
            solve = minimum(lambda: Solver("lexicographic", "daqp").solve(h), repeat)
            matmul = minimum(lambda: h.levels[-1].stacked[0].T @ h.levels[-1].stacked[0], repeat * 20)
        rows.append((threads, float(np.median(steps)), solve, matmul))
    del os.environ["HMT_BLAS_THREADS"]
    print("| BLAS threads | walk_forward step | 88-variable hierarchy, cold | M'M (97 x 88) |\n|---|---|---|---|")
    for threads, step, solve, matmul in rows:
        print(f"| {threads} | {step * US:.0f} | {solve * US:.0f} | {matmul * US:.1f} |")
    (_, s1, h1, m1), (_, s2, h2, m2) = rows
    print(f"| 2 / 1 | {s2 / s1:.2f} | {h2 / h1:.2f} | {m2 / m1:.2f} |")


def long_horizons(repeat: int) -> None:
    print("\n## 6. Long horizons: wpg04/walk_forward at N = 16 ... 64 (`bench_horizon.py`)\n")
    rows = bench_horizon.measure([(N, "auto") for N in bench_horizon.HORIZONS], repeat)
    bench_horizon.table(rows)
    first, last = rows[0], rows[-1]
    TARGETS.measured("N = 64 walking step", last["median"] * 1e3)
    TARGETS.measured("N = 64 steps not certified", last["steps"] - last["certified"])
    TARGETS.measured("N = 64 step / N = 16 step", last["median"] / first["median"])


def start_up(repeat: int) -> None:
    print("\n## 7. Start-up: whole processes, in turn (`bench_startup.py`; seconds of wall time)\n")
    with tempfile.TemporaryDirectory() as cwd:
        walls, _ = bench_startup.rounds(repeat, cwd, bench_startup.environment())
    base = float(np.median(walls[bench_startup.COMMANDS[0][0]]))
    print("| command | wall min | wall median | median - python -c pass |\n|---|---|---|---|")
    for label, w in walls.items():
        print(f"| {label} | {min(w):.3f} | {np.median(w):.3f} | {np.median(w) - base:.3f} |")
    TARGETS.measured("hmt --help, wall", float(np.median(walls["hmt --help"])))
    TARGETS.measured("hmt simulate wpg04/walk_forward -o x.mcap, wall",
                     float(np.median(walls["hmt simulate wpg04/walk_forward -o x.mcap"])))


@contextmanager
def guess_forced():
    """DAQP taken for a backend that keeps no working sets: every one-QP step asks for the
    shifted guess and hands it to DAQP."""
    kept = DaqpBackend.keeps_working_sets, DaqpBackend.has_working_set
    DaqpBackend.keeps_working_sets, DaqpBackend.has_working_set = False, lambda self, slot, H, m: False
    try:
        yield
    finally:
        DaqpBackend.keeps_working_sets, DaqpBackend.has_working_set = kept


def hot_starts(repeat: int) -> None:
    print("\n## 8. Hot starts of one-QP steps (µs per step; DAQP's time and iterations inside it)\n")
    print("| scenario | start | step | DAQP | iterations per step |\n|---|---|---|---|---|")
    for name, base in (("wpg04/walk_forward", []), ("wpg04/turn", []), ("pepper/s_curve", []),
                       ("wpg04/walk_forward", ["controller.horizon.N=64"])):
        starts = {"DAQP's kept working set (hmt)": ([], nullcontext), "the shifted guess at every step": ([], guess_forced),
                  "none (hot_start: none)": (["controller.solver.hot_start=none"], nullcontext)}
        for label, (overrides, context) in starts.items():
            scenario = load(name, base + overrides)
            name_shown = name + (f" ({', '.join(base)})" if base else "")
            with context():
                step, backend = per_step_minima(scenario, repeat)
                iterations = step_times(scenario, 1)["iterations"]
            print(f"| {name_shown} | {label} | {np.median(step) * US:.0f} | {np.median(backend) * US:.0f} | {iterations:.2f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    t0 = time.perf_counter()
    with threadpool_limits(1, user_api="blas"):
        steps = control_steps(args.repeat)
        walk = steps["wpg04/walk_forward"]
        walk_baselines(walk, args.repeat)
        walk_loop(walk, args.repeat)
        general(args.repeat)
    blas(walk, args.repeat)
    with threadpool_limits(1, user_api="blas"):
        long_horizons(max(args.repeat // 2, 2))
    start_up(args.repeat)
    with threadpool_limits(1, user_api="blas"):
        hot_starts(args.repeat)
    TARGETS.print()
    print(f"\n({args.repeat} repeats; the whole benchmark took {time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
