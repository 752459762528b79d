"""Building condensed matrices for N = 16 with 6 states (issue 3 benchmark).

The WPG case: the point mass controlled by the CoP position (6 states, 2 controls), per
interval T_k, with the CoP velocity as output.  Timed, medians over repetitions in one run:
    variant      condense() + condense_output() on 16 different intervals (3.7), (3.8)
    first        condense_first_varying() (3.9)
    invariant    condense_time_invariant() (3.11)
    axes         one axis (3 states) condensed, then I ⊠ Ū (3.31)-(3.32)
    matrices     building the 16 models themselves (cop_position_model)
Run: python benchmarks/bench_condensing.py [--repeat 200]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from humoto_cli.families.walking.point_mass import cop_position_model, omega
from humoto_cli.mpc.condensing import (condense, condense_axes, condense_first_varying, condense_output,
                                       condense_time_invariant)


def median_us(fn, repeat: int) -> float:
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=200)
    args = ap.parse_args()
    N, w = 16, omega(0.814)
    Tk = np.r_[0.04, np.full(N - 1, 0.1)]
    models = [cop_position_model(t, w) for t in Tk]
    A, B, D, E = ([getattr(m, f) for m in models] for f in "ABDE")
    one = [m.A[:3, :3] for m in models], [m.B[:3, :1] for m in models]
    rows = {
        "matrices": lambda: [cop_position_model(t, w) for t in Tk],
        "variant": lambda: condense_output(D, E, *condense(A, B)),
        "first": lambda: condense_first_varying(A[0], B[0], A[1], B[1], N),
        "invariant": lambda: condense_time_invariant(A[1], B[1], N),
        "axes": lambda: condense_axes(*condense(*one), axes=2, state=3, control=1),
    }
    print(f"{'path':<10} {'median µs':>10}   (N = {N}, 6 states, 2 controls)")
    for name, fn in rows.items():
        print(f"{name:<10} {median_us(fn, args.repeat):>10.1f}")


if __name__ == "__main__":
    main()
