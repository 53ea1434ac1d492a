"""Speed of the Exudyn model on the standard case, as ratios measured in one run.

    python benchmarks/bench_exudyn.py [--quick] [--repeat N] [--against DIR]

For element counts and step sizes, with the exact point-spring button and without a button
(grip.contact = 'none'), and the circle-cable button at the default resolution. Every
configuration runs N times (default 5) in interleaved rounds (no button, button, ... and, with
``--against``, this checkout and the other one alternately), so that load from other jobs on
the shared cores hits all alike; the best of N is kept. Each solve runs in a worker process
whose ``multibody`` is this checkout's (or DIR's), and is timed there by its CPU time (process
time) and its wall time.

Printed: per configuration the best CPU and wall time of solve() (build, integration, output)
and of the integration alone (wall), steps and Newton iterations; the button's overhead, button /
no button - 1 (targets: issue 4 <= +50 %, issue 16 <= +25 %); with ``--against DIR`` the
speed-up DIR / this checkout of each configuration (target, issue 16: >= 1.5 at the default
resolution with the button) and the largest difference of y_nock(t) between the two (the same
results: 0 where the arithmetic is the same). The load average is printed before and after.
Absolute times are this machine's.
"""

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
BUTTON, NONE = [], ["grip.contact=none"]


def worker() -> None:
    """Solve the configurations read from stdin (one JSON line each: sets, opts) and write one
    JSON line each: cpu, wall, integration [s], steps, newton_iterations, t, y_nock."""
    import time

    import multibody.arrow
    from bowarrow.case_file import load_case

    for text in sys.stdin:
        job = json.loads(text)
        case = load_case("kooi1998-linear", job["sets"])
        wall, cpu = time.perf_counter(), time.process_time()
        result = multibody.arrow.solve(case, **job["opts"])
        cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
        c = result.counters
        print(json.dumps({"cpu": cpu, "wall": wall, "integration": c["wall_time_integration_s"],
                          "steps": c["steps"], "newton_iterations": c["newton_iterations"],
                          "t": result.t.tolist(), "y_nock": result.series["y_nock"].tolist()}),
              flush=True)


class Worker:
    """A worker process on one checkout's code."""

    def __init__(self, root: Path):
        env = dict(os.environ, PYTHONPATH=str(root), PYTHONDONTWRITEBYTECODE="1")
        self.proc = subprocess.Popen([sys.executable, str(Path(__file__).resolve()), "--worker"],
                                     cwd=root, env=env, stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True)

    def solve(self, sets, opts) -> dict:
        self.proc.stdin.write(json.dumps({"sets": sets, "opts": opts}) + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError("the worker stopped (its error is above)")
        return json.loads(line)

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait()


def best_of(workers: dict, configs: list, repeat: int) -> dict:
    """{(tree, label): best record} over interleaved rounds: per record the smallest cpu, wall
    and integration time of the N runs, with the last run's counts and y_nock."""
    best = {}
    for _ in range(repeat):
        for label, sets, opts in configs:
            for tree, w in workers.items():
                rec = w.solve(sets, opts)
                old = best.get((tree, label))
                if old is not None:
                    for k in ("cpu", "wall", "integration"):
                        rec[k] = min(rec[k], old[k])
                best[(tree, label)] = rec
    return best


def max_difference(a: dict, b: dict) -> float:
    """max |y_nock| difference [m] on a's times (b interpolated; the same times give 0)."""
    import numpy as np

    return float(np.max(np.abs(np.asarray(a["y_nock"])
                               - np.interp(a["t"], b["t"], b["y_nock"]))))


def row(tree, n_el, step, label, newton, rec, extra=""):
    print(f"{tree:>6s} {n_el:8d} {step:9.1e} {label:>12s} {newton:>8s} {rec['cpu']:8.3f} "
          f"{rec['wall']:8.3f} {rec['integration']:11.3f} {rec['steps']:6d} "
          f"{rec['newton_iterations']:9d} {extra}", flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="default resolution only")
    parser.add_argument("--repeat", type=int, default=5, help="runs per configuration (best of)")
    parser.add_argument("--against", type=Path, help="another checkout to compare with")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker()
        return
    workers = {"this": Worker(HERE)}
    if args.against is not None:
        workers["other"] = Worker(args.against.resolve())
    grid = [(16, 1e-5)] if args.quick else [(8, 1e-5), (16, 1e-5), (32, 1e-5), (16, 5e-6),
                                            (16, 2e-5)]
    print(f"load average at start: {os.getloadavg()[0]:.2f} (2 cores); best of {args.repeat} "
          "interleaved runs; 'other' = " + str(args.against or "-"))
    print(f"{'tree':>6s} {'elements':>8s} {'step [s]':>9s} {'button':>12s} {'newton':>8s} "
          f"{'cpu [s]':>8s} {'wall [s]':>8s} {'integr. [s]':>11s} {'steps':>6s} "
          f"{'Newton it':>9s}")
    ratios = []
    for n_el, step in grid:
        for newton in ("modified", "full"):
            opts = {"n_elements": n_el, "step": step, "modified_newton": newton == "modified"}
            best = best_of(workers, [("none", NONE, opts), ("point", BUTTON, opts)], args.repeat)
            for tree in workers:
                for label in ("none", "point"):
                    row(tree, n_el, step, label, newton, best[(tree, label)])
            ratios.append((n_el, step, newton, best))
    circle = best_of(workers, [("circle", BUTTON, {"button": "circle-cable"})], args.repeat)
    for tree in workers:
        row(tree, 16, 1e-5, "circle-cable", "modified", circle[(tree, "circle")])
    summary(workers, ratios, circle)
    for w in workers.values():
        w.close()


def summary(workers, ratios, circle):
    """The ratios: the button's overhead, and the speed-up against the other checkout."""
    print("\nbutton overhead, button / no button - 1, cpu (wall) (targets <= +50 %, issue 4; "
          "<= +25 %, issue 16):")
    for n_el, step, newton, best in ratios:
        cells = [f"{tree} {best[(tree, 'point')]['cpu'] / best[(tree, 'none')]['cpu'] - 1:+.0%} "
                 f"({best[(tree, 'point')]['wall'] / best[(tree, 'none')]['wall'] - 1:+.0%})"
                 for tree in workers]
        print(f"  {n_el:3d} elements, step {step:.0e} s, {newton:8s} Newton: {', '.join(cells)}")
    if "other" in workers:
        print("\nspeed-up other / this, cpu (wall) (target >= 1.5, issue 16), and max |y_nock| "
              "difference [m]:")
        for n_el, step, newton, best in ratios + [(16, 1e-5, "modified", circle)]:
            for label in sorted({lab for _, lab in best}):
                a, b = best[("other", label)], best[("this", label)]
                print(f"  {n_el:3d} elements, step {step:.0e} s, {newton:8s} Newton, "
                      f"{label:>6s}: {a['cpu'] / b['cpu']:.2f} ({a['wall'] / b['wall']:.2f}), "
                      f"y_nock {max_difference(b, a):.2g}")
    print(f"\nload average at end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
