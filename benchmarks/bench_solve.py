"""hmt's solve against the raw backend call on the same QP (issue 2 benchmark).

WPG-like hierarchies (a 2-D point mass with jerk inputs, N = n/2 samples, T = 2/N s):
    2 levels: hard jerk bounds + CoP-in-footprint rows (two-sided)  |  CoM velocity tracking,
              CoP centring, jerk regularisation (least squares, weighted)
    3 levels: the same with the CoP centring moved to a third level
Timed, each as a median over repetitions, in the same run:
    raw daqp     daqp.solve on the QP of the 2-level problem (H, f, two-sided rows, bounds)
                 / DAQP's own hierarchical mode (break_points, soft weights) for 3 levels
    hmt qp       Solver("qp", "daqp").solve             (2 levels only)
    hmt qp warm  the same Solver object again on the same problem (warm working set)
    hmt lex      Solver("lexicographic", "daqp").solve
    hmt lex warm the same Solver object again on the same problem (warm working set)
Run: python benchmarks/bench_solve.py [--repeat 30]
"""

from __future__ import annotations

import argparse
import statistics
import time
from ctypes import c_int

import daqp
import numpy as np

from humoto_cli import Hierarchy, Level, Task, WeightedTask
from humoto_cli.solvers import Solver


def wpg_rows(n: int, seed: int = 0):
    """Rows of a 2-D LIPM preview: x = (jerk_x, jerk_y) stacked, N = n/2 per axis."""
    N = n // 2
    T, h, g = 2.0 / N, 0.8, 9.81
    A = np.array([[1, T, T * T / 2], [0, 1, T], [0, 0, 1]])
    B = np.array([T**3 / 6, T * T / 2, T])
    Uu = np.zeros((3 * N, N))  # condensed state (pos, vel, acc) over the horizon
    for k in range(N):
        for j in range(k + 1):
            Uu[3 * k:3 * k + 3, j] = np.linalg.matrix_power(A, k - j) @ B
    P, V, Acc = Uu[0::3], Uu[1::3], Uu[2::3]
    Z = P - h / g * Acc  # CoP (ZMP) of each sample
    rng = np.random.default_rng(seed)
    I = np.eye(2)
    cop = np.kron(I, Z)
    vel = np.kron(I, V)
    # feet: the first under the CoM at rest, then steps forward, alternating sideways
    steps_x = np.concatenate([[0.0], np.cumsum(rng.uniform(0.02, 0.08, 3))])
    steps_y = np.array([0.0, 0.05, -0.05, 0.05]) * rng.uniform(0.5, 1.0)
    foot = np.concatenate([np.repeat(steps_x, N // 4 + 1)[:N], np.repeat(steps_y, N // 4 + 1)[:N]])
    return cop, vel, foot, N


def hierarchy(n: int, levels: int, seed: int = 0) -> Hierarchy:
    cop, vel, foot, N = wpg_rows(n, seed)
    jerk = Task.bounds("jerk_bounds", n, range(n), -6.0, 6.0)
    support = Task("cop_in_support", cop, foot - 0.07, foot + 0.07)
    track = Task.equality("com_velocity", vel, np.concatenate([np.full(N, 0.1), np.zeros(N)]))
    centre = Task.equality("cop_centring", cop, foot)
    small = Task.equality("jerk_small", np.eye(n), 0.0)
    hard = Level((WeightedTask(jerk), WeightedTask(support)))
    if levels == 2:
        return Hierarchy({"jerk": n}, [hard, Level((WeightedTask(track, 1.0), WeightedTask(centre, 10.0), WeightedTask(small, 1e-4)))])
    return Hierarchy({"jerk": n}, [hard, Level((WeightedTask(track, 1.0), WeightedTask(small, 1e-4))), Level((WeightedTask(centre),))])


def raw_daqp_qp(h: Hierarchy):
    """The single QP of a 2-level hierarchy, as one would write it by hand for daqp."""
    (hard, soft) = h.levels
    M, lo, hi, w = soft.stacked
    H = 2 * (M.T * w) @ M
    f = -2 * M.T @ (w * lo)
    support = hard.entries[1].task
    bu = np.concatenate([np.full(h.n, 6.0), support.upper])
    bl = np.concatenate([np.full(h.n, -6.0), support.lower])
    sense = np.zeros(bu.size, dtype=c_int)
    C = np.array(support.A)  # a writable copy: daqp takes no read-only buffers
    return lambda: daqp.solve(H, f, C, bu, bl, sense)


def raw_daqp_hierarchy(h: Hierarchy):
    """DAQP's hierarchical mode on the same levels (soft weights set: raw least squares)."""
    rows = [lv.stacked for lv in h.levels[1:]]
    support = h.levels[0].entries[1].task
    A = np.vstack([support.A] + [r[0] for r in rows])
    bu = np.concatenate([np.full(h.n, 6.0), support.upper] + [r[2] for r in rows])
    bl = np.concatenate([np.full(h.n, -6.0), support.lower] + [r[1] for r in rows])
    sizes = np.cumsum([h.n + support.n_rows] + [r[0].shape[0] for r in rows])
    sense = np.zeros(bu.size, dtype=c_int)

    def run():
        m = daqp.Model()
        m.setup(np.eye(h.n), np.zeros(h.n), A, bu, bl, sense, break_points=sizes.astype(np.intc))
        rho = np.full(bu.size, m.settings["rho_soft"])
        m.soft_weights(rho_l=rho, rho_u=rho)
        m.update(sense=sense)
        return m.solve()

    return run


def median_time(fn, repeat: int) -> float:
    fn()  # warm-up (imports, allocation)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=30)
    args = ap.parse_args()
    print(f"{'n':>4} {'levels':>6} {'path':<16} {'median µs':>10} {'ratio':>7}")
    for n in (40, 80, 120):
        for levels in (2, 3):
            h = hierarchy(n, levels)
            raw = raw_daqp_qp(h) if levels == 2 else raw_daqp_hierarchy(h)
            t_raw = median_time(raw, args.repeat)
            rows = [("raw daqp" if levels == 2 else "raw daqp hier", t_raw)]
            if levels == 2:
                rows.append(("hmt qp", median_time(lambda: Solver("qp", "daqp").solve(h), args.repeat)))
                reused_qp = Solver("qp", "daqp")
                rows.append(("hmt qp warm", median_time(lambda: reused_qp.solve(h), args.repeat)))
            rows.append(("hmt lex", median_time(lambda: Solver("lexicographic", "daqp").solve(h), args.repeat)))
            reused = Solver("lexicographic", "daqp")
            rows.append(("hmt lex warm", median_time(lambda: reused.solve(h), args.repeat)))
            s = Solver("lexicographic", "daqp").solve(h)
            rows.append(("  backend part", s.backend_time_s))
            for name, t in rows:
                print(f"{n:>4} {levels:>6} {name:<16} {t * 1e6:>10.0f} {t / t_raw:>7.2f}")


if __name__ == "__main__":
    main()
