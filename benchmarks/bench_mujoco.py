"""Speed and accuracy of the MuJoCo model on the standard case, against the FD reference.

    python benchmarks/bench_mujoco.py [--quick] [--repeat N]

At the default resolution (32 segments, step 2 us) and two refinements that keep the step
proportional to h^2, as the explicit integrator's stability limit falls (64 segments at 0.5 us,
128 at 0.125 us; --quick: the default only): the best of N wall times of solve() (default 1),
the steps, the event steps redone, the stability limit 2/omega_max, and the differences against
FD at its default resolution and at 256 intervals and 5 us: the nock and head paths (max |dy|
over the FD excursion), t_l, t_g, t_f and the peak button force.
"""

import argparse
import time

import numpy as np

import fd_model.arrow
import multibody.mujoco
from bowarrow.case_file import load_case

LEVELS = ((32, 2e-6), (64, 5e-7), (128, 1.25e-7))


def max_relative(a, b, column):
    t = np.linspace(0.0, min(a.t[-1], b.t[-1]), 4000)
    d = np.interp(t, a.t, a.series[column]) - np.interp(t, b.t, b.series[column])
    return np.abs(d).max() / np.abs(b.series[column]).max()


def timed(solve, case, repeat, **opts):
    best, result = np.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        result = solve(case, **opts)
        best = min(best, time.perf_counter() - start)
    return best, result


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="the default resolution only")
    parser.add_argument("--repeat", type=int, default=1, help="runs per level (best of)")
    args = parser.parse_args()
    case = load_case("kooi1998-linear")
    references = {"FD default": timed(fd_model.arrow.solve, case, 1),
                  "FD 256/5us": timed(fd_model.arrow.solve, case, 1, n_intervals=256, dt=5e-6)}
    for name, (wall, fd) in references.items():
        print(f"{name}: {wall:.3f} s, t_f = {fd.events['t_f'] * 1e3:.5f} ms")
    print(f"{'segments':>8s} {'step [s]':>9s} {'limit [s]':>9s} {'wall [s]':>8s} {'steps':>7s} "
          f"{'redone':>6s}  against {'':10s} {'nock':>8s} {'head':>8s} {'dt_l [us]':>9s} "
          f"{'dt_g [us]':>9s} {'dt_f [us]':>9s} {'dR_peak':>9s}")
    for n, step in LEVELS[:1] if args.quick else LEVELS:
        limit = 2.0 / multibody.mujoco.linear_frequencies(case, n)[-1]
        wall, mj = timed(multibody.mujoco.solve, case, args.repeat, n_segments=n, step=step)
        for name, (_, fd) in references.items():
            dt = {k: (mj.events[k] - fd.events[k]) * 1e6 for k in ("t_l", "t_g", "t_f")}
            peak = np.abs(mj.series["R"]).max() / np.abs(fd.series["R"]).max() - 1
            print(f"{n:8d} {step:9.2e} {limit:9.2e} {wall:8.2f} {mj.counters['steps']:7d} "
                  f"{mj.counters['event_tries']:6d}  {name:18s} "
                  f"{max_relative(mj, fd, 'y_nock'):8.2e} {max_relative(mj, fd, 'y_head'):8.2e} "
                  f"{dt['t_l']:9.3f} {dt['t_g']:9.3f} {dt['t_f']:9.3f} {peak:+9.2e}", flush=True)


if __name__ == "__main__":
    main()
