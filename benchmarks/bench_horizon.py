"""Long horizons (issue 13, item 4): the walking MPC's step at N = 16 .. 64, all in this run.

For each N, ``wpg04/walk_forward`` with ``controller.horizon.N=N`` as shipped
(``model.parametrisation: auto``: the CoP as the solver's variables at short horizons, the DCM
beyond ``e^{2 ω N T} > 1e8``, :mod:`humoto_cli.families.walking.dcm`), and with
``--compare`` also forced into each parametrisation:

* the step (form + hierarchy + hot start + solve + record + advance): per control step the
  minimum over ``--repeat`` runs (after a warm-up run; the configurations in turn, round by
  round, so that a busy machine slows all alike), then the median over the steps, and its
  ratio to N = 16 of the same parametrisation; the same for the backend's calls within it
  (DAQP: its setup, i.e. the factorisation of a Hessian not seen in the last
  ``HESSIANS_PER_SLOT`` solves, and its solve; in the DCM beyond ``KEPT_FACTOR_N`` variables,
  DAQP with the factor kept by :mod:`humoto_cli.solvers.backends.kept_factor_backend`: its
  update, then one KKT solve on the last step's working set, or when that is not the
  optimum the rows transformed and DAQP on the least-distance form);
* how the solves ended: steps certified (``optimal``) / all, steps with warnings (weights
  beyond double precision, retries "solved afresh"), backend iterations per step;
* the conditioning of the objective level at every step of the run: the span of its
  effective row weights ``w |row|²`` (what the solvers warn about beyond 1e12) and ``κ(H)``
  (:func:`humoto_cli.sim.conditioning.condition_numbers`), the largest over the steps, in
  the solver's variables and, for the same states, in the CoP's (the DCM runs' records carry
  the step in the spec's variables).

With ``--daqp-alone``, ``auto`` also runs with the kept-factor route closed (every one-QP
solve by DAQP itself, which factorises each new Hessian:
:data:`humoto_cli.solvers.lexicographic.KEPT_FACTOR_N`), in the same rounds: the step before
and after :mod:`humoto_cli.solvers.backends.kept_factor_backend`.

With ``--profile``, each horizon of ``auto`` is then profiled (cProfile over ``--repeat``
runs after a warm-up): the phases of ``benchmarks/profile_step.py`` and, inside the level QP,
its parts (the Hessian, the reduction to the null space of level 1's pinned rows, the
regularity check, the kept factor's update, the working set's KKT solve, the rows), per
step, scaled to the unprofiled step as there.

Run (BLAS pinned, as the loop does):
``OPENBLAS_NUM_THREADS=1 PYTHONPATH=. python benchmarks/bench_horizon.py [--repeat 7] [--compare] [--daqp-alone] [--profile]``
(``--compare`` adds each parametrisation forced; the CoP's beyond N = 40 timed in one run
after its warm-up: several minutes at N = 64, where its steps take seconds).
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
from contextlib import contextmanager

import numpy as np

from closed_loop import Timings
from profile_step import _matches, breakdown

from humoto_cli.core.hierarchy import Status
from humoto_cli.families import load_scenario
from humoto_cli.paths import specs_dir
from humoto_cli.sim.conditioning import condition_numbers
from humoto_cli.sim.loop import Collect, run
from humoto_cli.solvers import lexicographic

HORIZONS = (16, 24, 32, 48, 64)
#: the parts of a level QP (after :data:`profile_step.PHASES`' "level QPs" row)
LEVEL_QP_PARTS = [
    ("build_qp (H, g, the rows in z)", 2, [("solvers/level_qp.py", "build_qp")]),
    ("level_hessian (2 Mzᵀ W Mz)", 3, [("solvers/level_qp.py", "level_hessian")]),
    ("Mz = M Z (null space of level 1's pinned rows)", 3, [("solvers/feasible_set.py", "reduce")]),
    ("needs_regularisation (a Cholesky of H)", 2, [("solvers/level_qp.py", "needs_regularisation")]),
    ("DAQP with a kept factor (its DAQP on the least-distance form within)", 2,
     [("backends/kept_factor_backend.py", "solve")]),
    ("the factor updated (R, R⁻¹ from the shared leading block)", 3, [("backends/kept_factor_backend.py", "update")]),
    ("the last working set's KKT solve and check", 3, [("backends/kept_working_set.py", "answer")]),
    ("the rows C R⁻¹ (their leading block kept)", 3, [("backends/kept_factor_backend.py", "rows")]),
]
#: the suffix of a parametrisation run with the kept-factor route closed (``--daqp-alone``)
DAQP_ALONE = " (DAQP alone)"


def weight_span(hierarchy) -> float:
    M, _, _, w = hierarchy.levels[-1].stacked
    eff = w * np.einsum("ij,ij->i", M, M)
    eff = eff[eff > 0]
    return float(eff.max() / eff.min())


def load(N: int, parametrisation: str):
    overrides = [f"controller.horizon.N={N}", f"controller.model.parametrisation={parametrisation.removesuffix(DAQP_ALONE)}"]
    return load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml", overrides)


@contextmanager
def route(parametrisation: str):
    """For a configuration asked ``... (DAQP alone)``: the kept-factor route closed meanwhile."""
    saved = lexicographic.KEPT_FACTOR_N
    if parametrisation.endswith(DAQP_ALONE):
        lexicographic.KEPT_FACTOR_N = 10**9
    try:
        yield
    finally:
        lexicographic.KEPT_FACTOR_N = saved


def once(s) -> list:
    """One run's records (the warm-up's: the conditioning and the solves' outcomes)."""
    keep = Collect()
    run(s, [keep])
    return keep.records


def timed(s) -> Timings:
    """One timed run: per step its times and whether it was certified, the records dropped
    (:class:`closed_loop.Timings`: a sink that kept them would time the benchmark's own
    memory)."""
    keep = Timings()
    run(s, [keep])
    return keep


def summary(N: int, parametrisation: str, s, runs: list[Timings], records: list) -> dict:
    """The row of one configuration: ``runs`` its timed runs, ``records`` its warm-up run's
    (a step counts as certified when it was in the warm-up and in every timed run)."""
    solved_in = "dcm" if type(s.model()).__name__ == "DcmWalkingModel" else "cop"
    steps = np.min([r.step_s for r in runs], axis=0)
    backend = np.min([r.backend_s for r in runs], axis=0)
    certified = np.all([r.certified for r in runs], axis=0) & [r.solution.status is Status.OPTIMAL for r in records]
    own = [(weight_span(r.hierarchy), condition_numbers(r.hierarchy)[0]) for r in records]
    if solved_in == "dcm":  # the same states in the CoP's variables
        cop = [s.program.hierarchy(r.program_step)[0] for r in records]
        cop = [(weight_span(h), condition_numbers(h)[0]) for h in cop]
    else:
        cop = own
    return {"N": N, "asked": parametrisation, "solved_in": solved_in, "steps": len(records),
            "median": float(np.median(steps)), "max": float(np.max(steps)), "runs": len(runs),
            "backend": float(np.median(backend)),
            "certified": int(np.count_nonzero(certified)),
            "warned": sum(bool(r.solution.warnings) for r in records),
            "afresh": sum(any("solved afresh" in w for w in r.solution.warnings) for r in records),
            "iterations": float(np.mean([r.solution.iterations for r in records])),
            "span": max(o[0] for o in own), "kappa": max(o[1] for o in own),
            "cop_span": max(c[0] for c in cop), "cop_kappa": max(c[1] for c in cop)}


def measure(configs: list[tuple[int, str]], repeat: int) -> list[dict]:
    """Every configuration run once as a warm-up, then ``repeat`` rounds of each in turn (so
    that a busy machine slows all alike); per step the minimum over the rounds."""
    scenarios = {c: load(*c) for c in configs}
    runs: dict = {c: [] for c in configs}
    records: dict = {}
    for c in configs:
        with route(c[1]):
            records[c] = once(scenarios[c])
    for _ in range(repeat):
        for c in configs:
            with route(c[1]):
                runs[c].append(timed(scenarios[c]))
    return [summary(*c, scenarios[c], runs[c], records[c]) for c in configs]


def table(rows: list[dict]) -> None:
    print("| N | parametrisation | steps | step median (ms) | / N = 16 | step max (ms) | backend median (ms) | certified "
          "| warned | solved afresh | iterations | weight span | κ(H) | CoP's weight span | CoP's κ(H) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    base = {}
    for r in rows:
        base.setdefault(r["asked"], r["median"])
        label = r["asked"] if r["asked"] == r["solved_in"] else f"{r['asked']} -> {r['solved_in']}"
        print(f"| {r['N']} | {label} | {r['steps']} | {r['median'] * 1e3:.3f} | {r['median'] / base[r['asked']]:.2f} "
              f"| {r['max'] * 1e3:.2f} | {r['backend'] * 1e3:.3f} | {r['certified']}/{r['steps']} | {r['warned']} | {r['afresh']} | {r['iterations']:.1f} "
              f"| {r['span']:.1e} | {r['kappa']:.1e} | {r['cop_span']:.1e} | {r['cop_kappa']:.1e} |", flush=True)


def profile(N: int, repeat: int, step_s: float) -> None:
    """The phases of ``auto`` at horizon ``N`` per step under cProfile, scaled by the
    unprofiled step ``step_s`` over the profiled one (see ``benchmarks/profile_step.py``)."""
    s = load(N, "auto")
    once(s)
    profiler, steps = cProfile.Profile(), 0
    for _ in range(repeat):
        profiler.enable()
        steps += len(timed(s).step_s)
        profiler.disable()
    stats = pstats.Stats(profiler)
    phases = breakdown(stats, steps)
    parts = [(label, depth, sum(v[3] for k, v in stats.stats.items() if any(_matches(k, r) for r in rules)) / steps)
             for label, depth, rules in LEVEL_QP_PARTS]
    at = next(i for i, (label, _, _) in enumerate(phases) if label.startswith("level QPs")) + 1
    phases[at:at] = parts
    scale = step_s / sum(t for label, depth, t in phases if depth == 0 and "sink" not in label)
    print(f"\n### N = {N}: per step, µs (profiled, and scaled by {scale:.2f} to the unprofiled step of {step_s * 1e6:.0f} µs)\n")
    print("| phase | profiled | scaled |\n|---|---|---|")
    for label, depth, t in phases:
        if t > 0:
            print(f"| {'&nbsp;' * 4 * depth}{label} | {t * 1e6:.0f} | {t * scale * 1e6:.0f} |", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--compare", action="store_true", help="also each parametrisation forced (the CoP's once)")
    ap.add_argument("--daqp-alone", action="store_true", help="also auto with the kept-factor route closed")
    ap.add_argument("--profile", action="store_true", help="then each horizon of auto profiled, phase by phase")
    ap.add_argument("--horizons", type=lambda v: tuple(int(x) for x in v.split(",")), default=HORIZONS)
    args = ap.parse_args()
    print(f"## wpg04/walk_forward at long horizons (per step the minimum over {args.repeat} runs, then the median)\n")
    configs = [(N, "auto") for N in args.horizons]
    if args.daqp_alone:
        configs += [(N, "auto" + DAQP_ALONE) for N in args.horizons]
    if args.compare:
        configs += [(N, "dcm") for N in args.horizons] + [(N, "cop") for N in args.horizons if N <= 40]
    rows = measure(configs, args.repeat)
    if args.compare:  # the CoP beyond N = 40: seconds per step, timed once after its warm-up
        rows += measure([(N, "cop") for N in args.horizons if N > 40], 1)
    table(rows)
    for asked in ("auto", "auto" + DAQP_ALONE) if args.daqp_alone else ("auto",):
        auto = [r for r in rows if r["asked"] == asked]
        first, last = auto[0], auto[-1]
        growth = (last["median"] / first["median"]) / (last["N"] / first["N"])
        certified, steps = sum(r["certified"] for r in auto), sum(r["steps"] for r in auto)
        print(f"\n{asked}: N = {last['N']} costs {last['median'] / first['median']:.2f}x the step of N = {first['N']} "
              f"({growth:.2f} of linear growth); {certified}/{steps} steps certified, "
              f"{sum(r['afresh'] for r in auto)} solved afresh")
    auto = [r for r in rows if r["asked"] == "auto"]
    if args.profile:
        for r in auto:
            profile(r["N"], args.repeat, r["median"])


if __name__ == "__main__":
    main()
