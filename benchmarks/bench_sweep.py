"""Wall time of ``paradox sweep`` (issue 17's targets: 1,000 FD points in <= 2 minutes and 200
points of both models in <= 3 minutes on 2 cores).

Each sweep is a Latin hypercube over the spine, the button stiffness, the head mass and the
brace height of the standard case at the models' default resolutions, run from an empty
directory through :func:`comparisons.studies.sweep.run` and written with
:func:`comparisons.report.sweep.write_sweep`, as the command does; it prints the wall time, the
time per run, the failures and the machine's load.

    python benchmarks/bench_sweep.py [--fd-points 1000] [--both-points 200] [--workers 2]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from comparisons.report.sweep import write_sweep
from comparisons.studies import sweep

SPEC = """\
[sweep]
case = "kooi1998-linear"
models = {models}
design = "lhs"
samples = {samples}
seed = 1

[vary]
"arrow.spine" = {{ min = 800, max = 1200 }}
"grip.button_stiffness" = {{ min = "300 N/m", max = "1500 N/m" }}
"arrow.head_mass" = {{ min = "50 gr", max = "70 gr" }}
"bow.brace_height" = {{ min = "0.20 m", max = "0.24 m" }}
"""


def measure(models: list[str], samples: int, workers: int) -> None:
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        path = Path(tmp) / "spec.toml"
        path.write_text(SPEC.format(models=repr(models).replace("'", '"'), samples=samples))
        load = os.getloadavg()[0]
        start = time.perf_counter()
        found = sweep.run(sweep.load_spec(path), Path(tmp) / "out", workers=workers,
                          progress=lambda text: None)
        solved = time.perf_counter() - start
        write_sweep(found, Path(tmp) / "out", "bench")
        total = time.perf_counter() - start
    failed = sum(r["status"] != "ok" for r in found.records.values())
    walls = {m: sum(found.records[k]["wall_time"] for (_, mm), k in found.keys.items() if mm == m)
             / samples for m in models}
    print(f"{samples:5d} points x {'+'.join(models):10s} {total:7.1f} s in all ({solved:6.1f} s "
          f"solving, {total - solved:4.1f} s writing), {total / samples / len(models):.3f} s a "
          f"run, {failed} failed; mean solve per run "
          + ", ".join(f"{m} {w:.3f} s" for m, w in walls.items())
          + f"; load average {load:.2f} -> {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    for (point, model), key in found.keys.items():
        if found.records[key]["status"] != "ok":
            print(f"  failed: point {point} {model}: {found.records[key]['message']}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fd-points", type=int, default=1000)
    parser.add_argument("--both-points", type=int, default=200)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    if args.fd_points:
        measure(["fd"], args.fd_points, args.workers)
    if args.both_points:
        measure(["fd", "exudyn"], args.both_points, args.workers)


if __name__ == "__main__":
    main()
