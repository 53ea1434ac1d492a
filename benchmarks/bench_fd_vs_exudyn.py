"""FD against Exudyn at equal accuracy on kooi1998-linear (issue 16: FD at least 10 x cheaper).

Each model is solved on a sequence of levels refined in space and time together (ratio 2; FD
N and dt = 1.28e-3 s / N, Exudyn n_elements and step = 1.6e-4 s / n_elements). Its accuracy at
a level is the nock-path RMS error against the model's own reference, the Richardson
extrapolation (order 2, the formal order of both) of its two finest levels on the finest level's
output times, as a fraction of the reference nock path's RMS (each model converges to its own
limit: Exudyn's arrow is axially elastic, FD's rigid, so neither is the other's reference). Its
cost is the CPU time of solve() (process time: less disturbed by the other jobs on the shared
cores than wall time; best of ``--repeat`` for levels under a second). The cost of an accuracy
``target`` is interpolated in log-log between the two levels that bracket it (extrapolated with
the last pair's slope, and marked so, if no level reaches it); the printed ratio is FD's cost
over Exudyn's, both measured in this run.

    /work/main/.venv/bin/python benchmarks/bench_fd_vs_exudyn.py [--fd-finest 1024]
        [--exudyn-finest 128] [--repeat 3] [--targets 1e-3,1e-4]

The finest Exudyn level (128 elements at 1.25 us) takes a minute or more.
"""

from __future__ import annotations

import argparse
import importlib.util
import itertools
import math
import time

import numpy as np

if __name__ == "__main__":   # measure the worktree this script lives in, not an installed copy
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import fd_model.arrow
import multibody.arrow
from bowarrow.case_file import load_case

#: dt * N [s] of FD's levels and step * n_elements of Exudyn's (their defaults: 128 at 1e-5 s,
#: 16 at 1e-5 s).
FD_STEP_PER_INTERVAL = 1.28e-3
EXUDYN_STEP_PER_ELEMENT = 1.6e-4

#: Levels under this CPU time [s] are repeated (best of --repeat).
REPEAT_BELOW = 1.0


def solve_level(model, case, space, repeat):
    """(best CPU time [s], result) of one level."""
    if model.startswith("fd"):
        run = lambda: fd_model.arrow.solve(case, space, FD_STEP_PER_INTERVAL / space,
                                           compiled=model == "fd-compiled")
    else:
        run = lambda: multibody.arrow.solve(case, n_elements=space,
                                            step=EXUDYN_STEP_PER_ELEMENT / space)
    best = math.inf
    for k in range(repeat):
        start = time.process_time()
        result = run()
        best = min(best, time.process_time() - start)
        if best > REPEAT_BELOW:
            break
    return best, result


def errors(results):
    """Nock-path RMS errors of each level against the Richardson extrapolation (order 2) of
    the two finest, as fractions of the reference path's RMS; the finest two are left out."""
    (_, fine), (_, mid) = results[-1], results[-2]
    t = fine.t
    y_fine = fine.series["y_nock"]
    y_ref = y_fine + (y_fine - np.interp(t, mid.t, mid.series["y_nock"])) / 3
    scale = float(np.sqrt(np.mean(y_ref**2)))
    out = []
    for space, res in results[:-2]:
        inside = t <= res.t[-1]
        diff = np.interp(t[inside], res.t, res.series["y_nock"]) - y_ref[inside]
        out.append((space, float(np.sqrt(np.mean(diff**2))) / scale))
    return out


def cost_at(target, levels):
    """CPU seconds at error ``target`` from [(error, cost)], log-log interpolation; and whether
    it is extrapolated."""
    pts = sorted(levels, reverse=True)                 # coarse (large error) to fine
    for (e1, c1), (e2, c2) in itertools.pairwise(pts):
        if e2 <= target <= e1:
            return _loglog(target, e1, c1, e2, c2), False
    (e1, c1), (e2, c2) = (pts[-2], pts[-1]) if target < pts[-1][0] else (pts[0], pts[1])
    return _loglog(target, e1, c1, e2, c2), True


def _loglog(x, x1, y1, x2, y2):
    slope = math.log(y2 / y1) / math.log(x2 / x1)
    return y1 * (x / x1) ** slope


def sequence(model, case, finest, coarsest, repeat):
    spaces = []
    space = coarsest
    while space <= finest:
        spaces.append(space)
        space *= 2
    runs = []
    for space in spaces:
        cpu, res = solve_level(model, case, space, repeat)
        print(f"  {model:6s} {space:5d} step {res.resolution.get('dt', res.resolution.get('step'))!s:>9} "
              f"{res.counters['steps']:7d} steps {cpu:9.3f} s CPU", flush=True)
        runs.append((space, cpu, res))
    errs = errors([(s, r) for s, _, r in runs])
    return [(e, cpu) for (_, e), (_, cpu, _) in zip(errs, runs)], [(s, e, c) for (s, e), (_, c, _)
                                                                  in zip(errs, runs)]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fd-finest", type=int, default=1024)
    parser.add_argument("--exudyn-finest", type=int, default=128)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--targets", default="1e-3,1e-4")
    args = parser.parse_args()
    case = load_case("kooi1998-linear")
    targets = [float(x) for x in args.targets.split(",")]
    print("kooi1998-linear; levels (space, step, steps, CPU of solve()):")
    fds = ["fd"] + (["fd-compiled"] if importlib.util.find_spec("numba") else [])
    if "fd-compiled" in fds:
        fd_model.arrow.solve(case, 16, 1e-4, compiled=True)    # load (or compile) it once
    fd = {name: sequence(name, case, args.fd_finest, 32, args.repeat) for name in fds}
    exu_pts, exu_rows = sequence("exudyn", case, args.exudyn_finest, 8, args.repeat)
    print("\nnock-path RMS error against the model's own Richardson reference (fraction of the "
          "reference's RMS):")
    print("| model | space | error | CPU [s] |\n|---|---|---|---|")
    for model, rows in [*((name, rows) for name, (_, rows) in fd.items()), ("exudyn", exu_rows)]:
        for space, err, cpu in rows:
            print(f"| {model} | {space} | {err:.3e} | {cpu:.3f} |")
    print("\n| accuracy | FD path | FD CPU [s] | Exudyn CPU [s] | FD / Exudyn | issue 16 'now' "
          "(target 0.1) |")
    print("|---|---|---|---|---|---|")
    now = {1e-3: "0.30", 1e-4: "0.57"}
    for target in targets:
        exu, exu_x = cost_at(target, exu_pts)
        for name, (pts, _) in fd.items():
            cost, fd_x = cost_at(target, pts)
            mark = " (extrapolated)" if fd_x or exu_x else ""
            print(f"| {target:.0e} | {name} | {cost:.4f}{' *' if fd_x else ''} | "
                  f"{exu:.3f}{' *' if exu_x else ''} | {cost / exu:.3f}{mark} | "
                  f"{now.get(target, '-')} |")
    print("* extrapolated beyond the levels run")


if __name__ == "__main__":
    main()
