"""Control-step time of the WPG v.04 scenarios (issue: below 1 ms median on 2 cores).

For each scenario, ``--repeat`` closed-loop runs; per control step: ``step`` = preview +
condensing + forming the hierarchy + solving + advancing the state, ``solve`` = the backend
calls alone.  Prints medians over all steps of all
runs, the max, and the ratio step / solve (what hmt adds around the backend), all measured
in this run.  Usage: ``python benchmarks/bench_walking.py [--repeat 5] [--backend daqp]``.
"""

from __future__ import annotations

import argparse

from closed_loop import step_times
from humoto_cli.families import load_scenario
from humoto_cli.paths import specs_dir


def measure(name: str, repeat: int, overrides: list[str]) -> dict:
    return step_times(load_scenario(specs_dir() / "wpg04" / f"{name}.yaml", overrides), repeat)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--backend", default="daqp")
    ap.add_argument("--method", default=None)
    args = ap.parse_args()
    overrides = [f"controller.solver.backend={args.backend}"]
    overrides += [f"controller.solver.method={args.method}"] if args.method else []
    measure("walk_forward", 1, overrides)  # warm-up (imports, caches of the interval patterns)
    print(f"backend {args.backend}, {args.repeat} runs each; times per control step")
    print(f"{'scenario':24s} {'steps':>5s} {'step median':>12s} {'step max':>10s} "
          f"{'solve median':>13s} {'step/solve':>10s} {'iter/step':>7s} {'run':>8s}")
    for name in ("walk_forward", "long_walk"):
        row(name, measure(name, args.repeat, overrides))
    print("\nhot start (walk_forward): what each step starts from")
    for mode in ("solution_and_active_set", "solution", "active_set", "none"):
        row(mode, measure("walk_forward", args.repeat, overrides + [f"controller.solver.hot_start={mode}"]))


def row(name: str, m: dict) -> None:
    print(f"{name:24s} {m['steps']:5d} {m['step_median'] * 1e3:9.3f} ms {m['step_max'] * 1e3:7.3f} ms "
          f"{m['solve_median'] * 1e3:10.3f} ms {m['step_median'] / m['solve_median']:9.1f}x "
          f"{m['iterations']:7.2f} {m['run']:6.3f} s")


if __name__ == "__main__":
    main()
