"""Control-step time of Pepper's MPC per model version, over one scenario (default
``pepper/s_curve``, a 10 Hz controller with a 1.5 s horizon).

For each version, ``--repeat`` closed-loop runs; per control step: ``step`` = preview +
condensing + forming the hierarchy + solving + advancing the state, ``solve`` = the backend
calls alone.  Prints medians over all steps of
all runs, the max, and the ratio of each version's step median to the baseline version's
(``--baseline``, default v1_sparse, the original's choice), all measured in this run; and
``step (min)``, per step the minimum over another ``--repeat`` runs, then the median over the
steps (the statistic of ``bench_steps.py`` and of issue 13's target, less noisy).
Usage: ``python benchmarks/bench_pepper.py [--scenario s_curve] [--repeat 5] [--backend daqp]``.
"""

from __future__ import annotations

import argparse

import numpy as np

from closed_loop import per_step_minima, step_times
from humoto_cli.families import load_scenario
from humoto_cli.families.pepper.two_point_mass import VERSIONS
from humoto_cli.paths import specs_dir


def measure(scenario: str, version: str, repeat: int, overrides: list[str]) -> dict:
    s = load_scenario(specs_dir() / f"{scenario}.yaml", overrides + [f"controller.model.version={version}"])
    out = step_times(s, repeat)
    out["step_min"] = float(np.median(per_step_minima(s, repeat)[0]))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="pepper/s_curve")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--backend", default="daqp")
    ap.add_argument("--baseline", default="v1_sparse", choices=VERSIONS)
    ap.add_argument("--versions", default="basic,v1,v1_sparse,v3", help="v2 is numerically singular and slow; add it explicitly")
    args = ap.parse_args()
    overrides = [f"controller.solver.backend={args.backend}"]
    measure(args.scenario, args.baseline, 1, overrides)  # warm-up (imports, condensing caches)
    versions = [v for v in args.versions.split(",") if v]
    results = {v: measure(args.scenario, v, args.repeat, overrides) for v in dict.fromkeys([args.baseline] + versions)}
    base = results[args.baseline]["step_median"]
    print(f"{args.scenario}, backend {args.backend}, {args.repeat} runs each; times per control step")
    print(f"{'version':10s} {'status':>8s} {'steps':>5s} {'step median':>12s} {'step max':>10s} "
          f"{'solve median':>13s} {'vs ' + args.baseline:>13s} {'run':>8s} {'step (min)':>11s}")
    for v in versions:
        m = results[v]
        print(f"{v:10s} {m['status']:>8s} {m['steps']:5d} {m['step_median'] * 1e3:9.3f} ms {m['step_max'] * 1e3:7.3f} ms "
              f"{m['solve_median'] * 1e3:10.3f} ms {m['step_median'] / base:12.2f}x "
              f"{m['run']:6.3f} s {m['step_min'] * 1e3:8.3f} ms")


if __name__ == "__main__":
    main()
