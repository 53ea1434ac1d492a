"""Speed of the whole shot in one Exudyn system (issue 18), and its step convergence.

    .venv/bin/python benchmarks/bench_shot.py [CASE] [--steps 1e-5,5e-6]

One run of :func:`multibody.shot.shot` per step at the default resolution (16 limb elements,
32 string segments, 16 arrow elements): wall and CPU time, steps, Newton iterations, the exit
speed, t_l, t_f, t_g, peak |R|, y_nock(t_l) and the largest energy-balance residual; with two
or more steps, each quantity's change from the finer step.
"""

import argparse
import itertools
import time

import numpy as np

from bowarrow import quantities
from bowarrow.case_file import load_case
from multibody.shot import shot

SHOWN = ("exit_speed", "t_l", "t_f", "t_g", "peak_R", "y_nock_t_l")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("case", nargs="?", default="kooi1998-modern")
    parser.add_argument("--steps", default="1e-5,5e-6")
    args = parser.parse_args()
    case = load_case(args.case)
    rows = []
    for step in (float(x) for x in args.steps.split(",")):
        wall, cpu = time.perf_counter(), time.process_time()
        run = shot(case, step=step)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        values = quantities.values(run.result)
        residual = np.abs(run.columns["energy_residual"]).max()
        counters = run.result.counters
        print(f"step {step:g} s: wall {wall:.1f} s, CPU {cpu:.1f} s, {counters['steps']} steps, "
              f"{counters['newton_iterations']} Newton iterations, energy residual "
              f"{residual:.3g} J")
        print("  " + ", ".join(f"{k} {values[k]:.7g}" for k in SHOWN))
        rows.append(values)
    for coarse, fine in itertools.pairwise(rows):
        print("change to the finer step: " + ", ".join(f"{k} {coarse[k] - fine[k]:+.3g}"
                                                      for k in SHOWN))


if __name__ == "__main__":
    main()
