"""Process timings of the ``paradox`` commands users wait for (issue 16's targets).

Each command runs as its own process (``python -m comparisons.cli ...`` from the checkout
given, so its imports count), the commands interleaved, ``--repeat`` rounds (at least 3); per
command the min and median wall time, the min and median CPU time (user + system of the
process and its workers) and the machine's 1-minute load before each round are printed. With
``--against DIR`` (another checkout, e.g. ``git archive main | tar -x -C /tmp/base``) every
command is also run from there in the same rounds, and the ratio of the medians printed (a
checkout without ``paradox run --no-figures`` can be compared on ``run+figure`` only). On a
loaded machine the CPU times are the comparable figures; the wall times are at least half of
them on 2 cores.

    python benchmarks/bench_commands.py                       # all commands, 3 rounds
    python benchmarks/bench_commands.py --only run,help --repeat 7
    python benchmarks/bench_commands.py --against /tmp/base --only bow

Each round writes into a fresh temporary directory, removed afterwards.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: name -> (arguments after ``paradox``, the target [s] of issue 16, the figure before it).
COMMANDS = {
    "help": (["--help"], 0.3, "1.06 s CPU"),
    "run": (["run", "kooi1998-linear", "--model", "fd", "--out", "{out}", "--no-figures"], 0.4,
            "1.29 / 1.46 s (with overview.png)"),
    "run+figure": (["run", "kooi1998-linear", "--model", "fd", "--out", "{out}"], None,
                   "1.29 / 1.46 s"),
    "report": (["report", "kooi1998-linear", "--out", "{out}"], 10.0, "26-28 s; ~70 s since"),
    "bow": (["bow", "generic-recurve-66", "--out", "{out}"], 8.0, "13-22 s"),
}


def timed(argv: list[str], checkout: Path) -> tuple[float, float]:
    """(wall, CPU) seconds of one run of ``paradox argv`` from ``checkout``; the CPU time is
    that of the process and of every process it waited for (its workers)."""
    with tempfile.TemporaryDirectory(prefix="bench-commands-") as scratch:
        args = [a.replace("{out}", str(Path(scratch) / "out")) for a in argv]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "comparisons.cli", *args], cwd=checkout,
                              check=False, capture_output=True, text=True)
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"paradox {' '.join(args)} failed ({done.returncode}):\n{done.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", default=",".join(COMMANDS),
                        help=f"comma-separated commands among {', '.join(COMMANDS)}")
    parser.add_argument("--repeat", type=int, default=3, help="rounds (>= 3)")
    parser.add_argument("--against", type=Path, default=None,
                        help="another checkout whose commands run in the same rounds")
    args = parser.parse_args(argv)
    names = [n.strip() for n in args.only.split(",") if n.strip()]
    unknown = [n for n in names if n not in COMMANDS]
    if unknown or args.repeat < 3:
        parser.error(f"--only {unknown} unknown or --repeat {args.repeat} < 3")
    checkouts = {"this": ROOT} | ({"against": args.against.resolve()} if args.against else {})
    times = {(n, c): [] for n in names for c in checkouts}
    loads = []
    for k in range(args.repeat):
        loads.append(os.getloadavg()[0])
        for name in names:
            for label, checkout in checkouts.items():
                times[name, label].append(timed(COMMANDS[name][0], checkout))
        print(f"round {k + 1}/{args.repeat} done (load {loads[-1]:.2f})", file=sys.stderr)
    print(f"{os.cpu_count()} cores; 1-minute load before the rounds: "
          + ", ".join(f"{x:.2f}" for x in loads))
    print(f"{'command':12s} {'checkout':8s} {'wall min':>9s} {'median':>8s} {'CPU min':>8s} "
          f"{'median':>8s}  target   before (issue 16)")
    for name in names:
        _, target, before = COMMANDS[name]
        for label in checkouts:
            wall = [w for w, _ in times[name, label]]
            cpu = [c for _, c in times[name, label]]
            print(f"{name:12s} {label:8s} {min(wall):8.2f}s {statistics.median(wall):7.2f}s "
                  f"{min(cpu):7.2f}s {statistics.median(cpu):7.2f}s  "
                  f"{'-' if target is None else f'{target:g} s':7s}  {before}")
        if args.against:
            ratio = (statistics.median(w for w, _ in times[name, "against"])
                     / statistics.median(w for w, _ in times[name, "this"]))
            print(f"{'':12s} median wall time of the other checkout / this one: {ratio:.2f}")


if __name__ == "__main__":
    main()
