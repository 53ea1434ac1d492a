"""Benchmark of the FD reference solver on the standard case (issue 3, "Speed").

Prints, for grid intervals N and time step dt refined together (dt = 1.28e-3 s / N), the wall
time, the steps, and the errors against the Richardson extrapolation of the finest runs: the
events (t_f, the on/off times of the main contact interval), the nock path (max over the run, as
a fraction of its peak) and the peak |R|. The observed order is not assumed to be the formal 2
(the contact switches and the rough start make it lower): for each quantity q it is estimated
from the three finest runs, p = log2(|q_3 - q_2| / |q_2 - q_1|) (q_1 the finest; the nock path in
the max norm), printed, and the extrapolation is q_ext = q_1 + (q_1 - q_2)/(2^p - 1).

Then the per-step cost at the default resolution and at N = 1024, for the Python step and (with
numba installed) the compiled march, against one banded solve of the same size: the time loop's
seconds (setup and output excluded) per banded solve (location trials included) and per time
step, over the seconds of one LAPACK dpbtrs call (the back-substitution with a factor
already computed; issue 16: at most 1.5x) and of one dpbsv call (banded Cholesky factorization
and solve, N + 1 unknowns, three super-diagonals, which a step with a changing matrix calls),
measured in this process, interleaved, best of ``--repeat`` (the machine is shared: the best is
the least disturbed); scipy.linalg.solveh_banded, the usual way to call it, for comparison. The
share of solve() outside the loop (the grid, the Result), and the tabulated forward motion of
kooi1998-modern (built, and from the process's cache). Last, these figures as a table against
issue 16's "now" column.

    /work/main/.venv/bin/python benchmarks/bench_fd.py [--finest 1024] [--repeat 10] [--quick]

``--quick``: finest N = 512, 3 rounds.
"""

from __future__ import annotations

import argparse
import importlib.util
import time
import timeit

import numpy as np
from scipy.linalg import solveh_banded
from scipy.linalg.lapack import dpbsv, dpbtrf, dpbtrs

if __name__ == "__main__":   # measure the worktree this script lives in, not an installed copy
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import fd_model.arrow
from bowarrow.case_file import load_case
from bowarrow.forward import ForwardMotion, table_motion
from fd_model.arrow.discretization import BeamGrid

STEP_PER_INTERVAL = 1.28e-3  # dt * N [s]: dt = 1e-5 s at N = 128


def main_interval(result):
    """The longest contact interval [on, off] [s]."""
    return max(result.events["contact_intervals"], key=lambda iv: iv[1] - iv[0])


def summary(result, t_common):
    on, off = main_interval(result)
    return {"t_f": result.events["t_f"], "on": on, "off": off,
            "nock": np.interp(t_common, result.t, result.series["y_nock"]),
            "R_peak": np.abs(result.series["R"]).max()}


def solve_timed(case, n):
    dt = STEP_PER_INTERVAL / n
    start = time.perf_counter()
    result = fd_model.arrow.solve(case, n, dt)
    return result, time.perf_counter() - start


def per_step_cost(case, n, dt, repeat, compiled):
    """Best of ``repeat`` interleaved rounds: seconds of the time loop (the Python step, or the
    compiled march if ``compiled``) per banded solve and per time step, of one dpbtrs, dpbsv and
    solveh_banded call on the step matrix K_b + 4/dt^2 M, and the share of solve() outside the
    loop; and the solves and steps of a run."""
    grid = BeamGrid(case, n)
    ab = np.asfortranarray(grid.bending_band.copy())
    ab[-1] += 4 / dt**2 * grid.mass
    factor, _ = dpbtrf(ab)
    b = np.ones(n + 1)
    rounds = {k: [] for k in ("solve", "step", "dpbtrs", "dpbsv", "solveh_banded", "outside")}
    for _ in range(repeat):
        result = fd_model.arrow.solve(case, n, dt, compiled=compiled)
        counters = result.counters
        rounds["solve"].append(counters["loop_seconds"] / counters["solves"])
        rounds["step"].append(counters["loop_seconds"] / counters["steps"])
        rounds["outside"].append(1 - counters["loop_seconds"] / result.wall_time)
        rounds["dpbtrs"].append(timeit.timeit(lambda: dpbtrs(factor, b), number=1000) / 1000)
        rounds["dpbsv"].append(timeit.timeit(lambda: dpbsv(ab, b), number=1000) / 1000)
        rounds["solveh_banded"].append(timeit.timeit(lambda: solveh_banded(ab, b),
                                                     number=1000) / 1000)
    best = {k: min(v) for k, v in rounds.items()}
    return best, counters["solves"], counters["steps"]


def forward_motion_cost(repeat):
    """CPU seconds of ForwardMotion(kooi1998-modern): built (the cache cleared), best of
    ``repeat``, and from the cache."""
    case = load_case("kooi1998-modern")
    built, cached = [], []
    for _ in range(repeat):
        table_motion.cache_clear()
        start = time.process_time()
        ForwardMotion(case)
        built.append(time.process_time() - start)
        start = time.process_time()
        ForwardMotion(case)
        cached.append(time.process_time() - start)
    return min(built), min(cached)


def observed_order(coarse, mid, fine):
    """p = log2(|coarse - mid| / |mid - fine|) (max norm for arrays)."""
    return float(np.log2(np.abs(coarse - mid).max() / np.abs(mid - fine).max()))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--finest", type=int, default=1024, help="finest N (a power of 2)")
    parser.add_argument("--repeat", type=int, default=10, help="rounds of the per-step timing")
    parser.add_argument("--quick", action="store_true", help="finest N = 512, 3 rounds")
    args = parser.parse_args()
    if args.quick:
        args.finest, args.repeat = 512, 3
    case = load_case("kooi1998-linear")
    ns = [32 * 2**k for k in range(int(np.log2(args.finest / 32)) + 1)]
    t_common = np.linspace(0.0, fd_model.arrow.solve(case, 16, 1e-4).t[-1], 2001)
    runs = {}
    for n in ns:
        result, wall = solve_timed(case, n)
        runs[n] = (result, wall, summary(result, t_common))
    fine, mid, coarse = (runs[n][2] for n in ns[:-4:-1])
    keys = ("t_f", "on", "off", "nock", "R_peak")
    order = {k: observed_order(coarse[k], mid[k], fine[k]) for k in keys}
    ref = {k: fine[k] + (fine[k] - mid[k]) / (2 ** order[k] - 1) for k in keys}
    peak = np.abs(ref["nock"]).max()
    print(f"standard case kooi1998-linear, reference: Richardson from N = {ns[-2]}, {ns[-1]} with "
          f"the observed order p from N = {ns[-3]}, {ns[-2]}, {ns[-1]}:")
    print("  p: " + ", ".join(f"{k} {order[k]:.2f}" for k in keys))
    print(f"reference: t_f = {ref['t_f'] * 1e3:.5f} ms, main contact [{ref['on'] * 1e3:.5f}, "
          f"{ref['off'] * 1e3:.5f}] ms, nock peak {peak * 1e3:.4f} mm, peak |R| "
          f"{ref['R_peak']:.4f} N")
    print(f"{'N':>5} {'dt [us]':>8} {'steps':>6} {'wall [s]':>9} {'err t_f [ms]':>13} "
          f"{'err on [ms]':>12} {'err off [ms]':>13} {'nock err/peak':>14} {'err |R|max':>10}")
    for n in ns:
        result, wall, s = runs[n]
        print(f"{n:5d} {STEP_PER_INTERVAL / n * 1e6:8.3f} {result.counters['steps']:6d} "
              f"{wall:9.3f} {abs(s['t_f'] - ref['t_f']) * 1e3:13.2e} "
              f"{abs(s['on'] - ref['on']) * 1e3:12.2e} {abs(s['off'] - ref['off']) * 1e3:13.2e} "
              f"{np.abs(s['nock'] - ref['nock']).max() / peak:14.2e} "
              f"{abs(s['R_peak'] - ref['R_peak']):10.2e}")
    print_costs(case, args.repeat)


def print_costs(case, repeat):
    """The per-step costs of both paths at the default N and at N = 1024, the tabulated
    forward motion, and the table against issue 16's figures."""
    paths = [False] + ([True] if importlib.util.find_spec("numba") else [])
    if True in paths:
        fd_model.arrow.solve(case, 16, 1e-4, compiled=True)     # load (or compile) it once
    table = []
    for n, rounds in ((fd_model.arrow.DEFAULT_INTERVALS, repeat), (1024, 2)):
        dt = STEP_PER_INTERVAL / n
        for compiled in paths:
            best, solves, steps = per_step_cost(case, n, dt, rounds, compiled)
            label = "compiled march" if compiled else "Python step"
            print(f"per-step cost, N = {n}, dt = {dt * 1e6:g} us, {label} (best of {rounds}; "
                  f"{steps} steps, {solves} banded solves with the location trials):")
            print(f"  time loop        {best['solve'] * 1e6:6.1f} us per banded solve, "
                  f"{best['step'] * 1e6:6.1f} us per step; outside the loop (grid, Result) "
                  f"{best['outside'] * 100:.0f} % of solve()")
            for name in ("dpbtrs", "dpbsv", "solveh_banded"):
                print(f"  {name:<16s} {best[name] * 1e6:6.1f} us per call, N + 1 = {n + 1}, "
                      "3 super-diagonals")
            table.append((n, label, best))
    built, cached = forward_motion_cost(repeat)
    print(f"forward motion of kooi1998-modern: {built:.4f} s CPU built, {cached * 1e3:.2f} ms "
          "cached")
    print("\n| what | issue 16 'now' | measured |\n|---|---|---|")
    for n, label, best in table:
        now = "3.0-3.3 x dpbsv" if n == fd_model.arrow.DEFAULT_INTERVALS and "Python" in label else "-"
        print(f"| FD loop per step, N = {n}, {label}: / one dpbtrs (target <= 1.5), / one dpbsv "
              f"| {now} | {best['step'] / best['dpbtrs']:.2f}, {best['step'] / best['dpbsv']:.2f} |")
    for n, label, best in table[:len(paths)]:
        print(f"| FD solve() outside the loop, {label} | 24 % (the Result) | "
              f"{best['outside'] * 100:.0f} % |")
    print(f"| tabulated forward motion, kooi1998-modern | 0.8-1.1 s CPU | {built:.3f} s "
          f"({cached * 1e3:.2f} ms cached) |")


if __name__ == "__main__":
    main()
