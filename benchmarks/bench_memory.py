"""Peak resident memory of long closed-loop runs (issue 12's bars): a run of 10,000 control
steps peaks under 250 MB, and uses at most 20 MB more than one of 1,000 steps.

Each run is `hmt simulate ... -o run.mcap --json` in a fresh process (the MCAP log written, as
a user runs it); its peak RSS is the child's ``ru_maxrss`` from ``os.wait4``.  BLAS pinned to
one thread.  Run: ``python benchmarks/bench_memory.py [--quick]``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time

CASES = [  # (label, scenario, overrides for ~1,000 steps, overrides for ~10,000 steps)
    ("pepper/stand", "pepper/stand", ["motion.0.duration=100"], ["motion.0.duration=1000"]),
    ("wpg04/long_walk", "wpg04/long_walk", ["controller.gait.steps=121"], ["controller.gait.steps=1246"]),
]


def measure(scenario: str, overrides: list[str]) -> tuple[int, float, float]:
    """(control steps, peak RSS in MB, wall seconds) of one run in a fresh process."""
    with tempfile.TemporaryDirectory() as tmp:
        args = [sys.executable, "-c", "from humoto_cli.cli import run; run()", "simulate", scenario, "-o",
                os.path.join(tmp, "run.mcap"), "--json"] + [a for o in overrides for a in ("--set", o)]
        env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
        with open(os.path.join(tmp, "out.json"), "w+b") as out, open(os.path.join(tmp, "err.txt"), "w+b") as err:
            t0 = time.perf_counter()
            proc = subprocess.Popen(args, stdout=out, stderr=err, env=env)
            _, status, usage = os.wait4(proc.pid, 0)  # this child's own peak
            wall = time.perf_counter() - t0
            if status:
                err.seek(0)
                raise SystemExit(f"{scenario} {overrides}: exit status {status}\n{err.read().decode()}")
            out.seek(0)
            summary = json.loads(out.read())
    return summary["steps"], usage.ru_maxrss / 1024, wall


def main() -> None:
    quick = "--quick" in sys.argv
    print(f"{'run':<18} {'steps':>7} {'peak RSS':>10} {'wall':>8}   {'steps':>7} {'peak RSS':>10} {'wall':>8}   {'growth':>8}")
    for label, scenario, short, long in CASES:
        n1, m1, w1 = measure(scenario, short)
        if quick:
            print(f"{label:<18} {n1:>7} {m1:>8.1f} MB {w1:>7.1f}s")
            continue
        n2, m2, w2 = measure(scenario, long)
        print(f"{label:<18} {n1:>7} {m1:>8.1f} MB {w1:>7.1f}s   {n2:>7} {m2:>8.1f} MB {w2:>7.1f}s   {m2 - m1:>+6.1f} MB")


if __name__ == "__main__":
    main()
