"""Run many solves through a :class:`concurrent.futures.Executor`, with progress and failures kept.

A :class:`Task` is one solve: a model's solve function (``"module:function"``), the resolved case
values (a picklable dict, rebuilt into a :class:`bowarrow.case.Case` in the worker) and the
solver's options. :func:`run_tasks` submits the tasks (longest first, by their ``cost``), and
``reduce(result) -> dict`` turns each :class:`bowarrow.result.Result` into a small picklable
record in the worker, so no Result crosses a process boundary.

A solve that raises one of ``failures`` (default :class:`bowarrow.errors.SolverError`,
:class:`bowarrow.errors.CaseError` and :class:`bowarrow.errors.OptionError`), or whose solve function
does not exist (a model not available in this version), gives a record with
``status = 'failed'`` and the message, and the others go on; so does ``reduce`` raising one of
them (the message starts "metrics: "). Any other exception stops the run (a bug). The default
executor is a ProcessPoolExecutor with ``os.cpu_count()`` workers; any other executor works (a
ThreadPoolExecutor in tests, ``dask.distributed``'s ``client.get_executor()``).
"""

from __future__ import annotations

import importlib
import os
import sys
import time
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field

from bowarrow import interrupt
from bowarrow.errors import CaseError, OptionError, SolverError

#: Exceptions of a solve that make a failed record instead of stopping the run.
FAILURES = (SolverError, CaseError, OptionError)


@dataclass(frozen=True, eq=False)
class Task:
    """One solve.

    Attributes
    ----------
    label : str
        Unique name of the task (progress lines, record keys).
    solver : str
        ``"module:function"``, called as ``function(case, **options)``; or a picklable callable.
    values, provenance : dict
        The resolved case (``Case.values``, ``Case.provenance``).
    options : dict
        Keyword options of the solve.
    cost : float
        Relative expected wall time (tasks run longest first).
    """

    label: str
    solver: object
    values: dict
    provenance: dict = field(default_factory=dict)
    options: dict = field(default_factory=dict)
    cost: float = 1.0


def resolve_solver(solver):
    """The callable of ``"module:function"`` (a callable is returned as it is).

    Raises
    ------
    OptionError
        If the module or the function does not exist (the model is not available)."""
    if callable(solver):
        return solver
    module, _, name = str(solver).partition(":")
    try:
        function = getattr(importlib.import_module(module), name or "solve")
    except (ImportError, AttributeError) as err:
        raise OptionError(f"solver {solver!r} is not available in this version ({err})") from None
    return function


def worker_pool(workers: int | None = None) -> ProcessPoolExecutor:
    """A process pool of ``workers`` (default ``os.cpu_count()``) workers that die with their
    parent (:func:`bowarrow.interrupt.die_with_parent`), started before it returns.

    The workers are forked here, from the calling thread: the kernel sends a worker its death
    signal when the thread that forked it ends, so a pool that other threads submit to is made
    in the main thread."""
    pool = ProcessPoolExecutor(max_workers=workers or os.cpu_count(),
                               initializer=interrupt.die_with_parent)
    pool.submit(int).result()                    # forks every worker (the fork start method)
    return pool


def stop_workers(executor: ProcessPoolExecutor) -> None:
    """Cancel what has not started and terminate the pool's worker processes (their running
    solves are abandoned), then let the pool shut down."""
    processes = list((getattr(executor, "_processes", None) or {}).values())
    executor.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()
    for process in processes:
        process.join(timeout=5)


def run_task(task: Task, reduce, failures=FAILURES) -> dict:
    """Solve one task (in a worker); returns its record.

    The record holds ``label``, ``status`` ('ok' or 'failed'), ``message``, ``error`` (the
    exception's class name, failures only), ``wall_time`` [s] and, if ok, ``reduce(result)``
    merged in."""
    from bowarrow.case_file import case_from_values

    start = time.perf_counter()
    try:
        solve = resolve_solver(task.solver)
        case = case_from_values(task.values, task.provenance)
        result = solve(case, **task.options)
    except failures as err:
        return {"label": task.label, "status": "failed", "error": type(err).__name__,
                "message": str(err), "wall_time": time.perf_counter() - start}
    wall = time.perf_counter() - start
    try:
        metrics = reduce(result)
    except failures as err:
        return {"label": task.label, "status": "failed", "error": type(err).__name__,
                "message": f"metrics: {err}", "wall_time": wall}
    return {"label": task.label, "status": "ok", "error": "", "message": result.message,
            "wall_time": wall, **metrics}


def print_progress(text: str) -> None:
    """The default progress display: one line on stderr, flushed."""
    print(text, file=sys.stderr, flush=True)


def run_tasks(tasks, reduce, executor: Executor | None = None, workers: int | None = None,
              progress=print_progress, failures=FAILURES, done=None) -> dict:
    """Run every task through ``executor``; returns {label: record}, failures included.

    Parameters
    ----------
    tasks : sequence of Task
        Labels must be unique.
    reduce : callable
        ``reduce(result) -> dict`` (picklable for a process pool: a module-level function).
    executor : concurrent.futures.Executor, optional
        Default: a ProcessPoolExecutor with ``workers`` (os.cpu_count()) workers, shut down at
        the end.
    progress : callable
        ``progress(text)`` once per finished task.
    failures : tuple of exception classes
        Recorded as failed runs (see the module docstring).
    done : callable, optional
        ``done(label, record)`` once per finished task, as it finishes, before ``progress`` (a
        caller keeping records across interrupted runs).
    """
    labels = [t.label for t in tasks]
    if len(set(labels)) != len(labels):
        raise ValueError("run_tasks: task labels must be unique")
    own = executor is None
    if own:
        executor = worker_pool(workers)
    records = {}
    try:
        futures = {executor.submit(run_task, task, reduce, failures): task
                   for task in sorted(tasks, key=lambda t: -t.cost)}
        for k, future in enumerate(as_completed(futures), start=1):
            try:
                record = future.result()
            except BaseException:                # a bug, not a solver failure: stop the run
                for pending in futures:
                    pending.cancel()
                raise
            task = futures[future]
            records[task.label] = record
            if done is not None:
                done(task.label, record)
            state = "done" if record["status"] == "ok" else "FAILED: " + record["message"]
            progress(f"[{k}/{len(futures)}] {task.label} {state} ({record['wall_time']:.2f} s)")
    except BaseException:
        if own:                                  # an interrupt or a bug: stop the workers now
            stop_workers(executor)
        raise
    if own:
        executor.shutdown(wait=True)
    return {label: records[label] for label in labels}
