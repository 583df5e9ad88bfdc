"""Where a suite's runs execute: a local process pool, or a Ray cluster.

Both run *units*: a population of training runs (:mod:`aac_rl.experiments.populations`) or
a single ticket (a test). Neither backend schedules anything itself. Locally,
``concurrent.futures`` runs the units whose source runs have finished in ``jobs`` worker
processes (``spawn``-started, as torchrl requires, and ending with the suite's process:
:func:`worker_pool`); on Ray, each unit is a task whose arguments
include the object references of the units holding its sources, so Ray's own scheduler orders
and places them. Both report every outcome through ``on_outcome`` as
soon as it is known, in completion order.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from aac_rl.experiments.populations import Unit, unit_ids, unit_sources
from aac_rl.experiments.worker import Outcome, run_unit

OnOutcome = Callable[[Outcome], None]


def run_local(units: Sequence[Unit], *, jobs: int, on_outcome: OnOutcome) -> None:
    """Run ``units`` (tickets or populations, each after the units holding its sources) in
    ``jobs`` processes."""
    waiting = list(units)
    pending_ids = {run_id for unit in units for run_id in unit_ids(unit)}
    results: dict[str, Outcome] = {}
    with worker_pool(jobs) as pool:
        running: dict[Future, Unit] = {}
        while waiting or running:
            for unit in list(waiting):
                sources = unit_sources(unit)
                if any(s in pending_ids and s not in results for s in sources):
                    continue  # a source run is still to come
                waiting.remove(unit)
                after = [results[s] for s in sorted(sources) if s in results]
                if any(not outcome.ok for outcome in after):
                    _report(run_unit(unit, *after), results, on_outcome)
                else:
                    running[pool.submit(run_unit, unit)] = unit
            if not running:
                break  # sources precede their dependents, so nothing is left waiting
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in finished:
                unit = running.pop(future)
                try:
                    outcomes = future.result()
                except BrokenProcessPool as error:  # a worker died (e.g. killed for memory)
                    outcomes = [Outcome(run_id, "failed", error=f"worker process died: {error}")
                                for run_id in unit_ids(unit)]
                _report(outcomes, results, on_outcome)


def worker_pool(jobs: int) -> ProcessPoolExecutor:
    """``jobs`` ``spawn``-started worker processes that end when this process does.

    A worker busy training never hears of its parent's death: a suite killed by a signal
    (``kill``, the OOM killer) runs no shutdown, and its workers would train on unseen, using
    the cores, with results that no one copies into the results folder. So each worker
    watches its parent (:func:`exit_with_parent`); a run cut short this way resumes from its
    last checkpoint in the next suite, as after any kill.
    """
    context = multiprocessing.get_context("spawn")
    return ProcessPoolExecutor(max_workers=jobs, mp_context=context,
                               initializer=exit_with_parent, initargs=(os.getpid(),))


def exit_with_parent(parent: int, interval: float = 1.0) -> None:
    """End this process within ``interval`` seconds of process ``parent`` ending (POSIX, where
    an orphan is handed to another parent), from a daemon thread started here."""
    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(interval)
        os._exit(1)  # no clean-up to wait for: checkpoints are written to a file and renamed

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


def run_ray(units: Sequence[Unit], *, address: str | None, num_cpus: int,
            on_outcome: OnOutcome) -> None:
    """Run ``units`` as Ray tasks, one CPU per worker thread, on the cluster at ``address``;
    with no address, on a local Ray runtime of ``num_cpus`` CPUs (no dashboard) started for
    these units and shut down after them. A runtime already initialised in this process is
    used as it is."""
    ray = import_ray()
    started = not ray.is_initialized()
    if started and address is None:
        ray.init(num_cpus=num_cpus, include_dashboard=False)
    elif started:
        ray.init(address=address)
    try:
        _run_ray_tasks(ray, units, on_outcome)
    finally:
        if started:
            ray.shutdown()


def _run_ray_tasks(ray, units: Sequence[Unit], on_outcome: OnOutcome) -> None:
    remote_unit = ray.remote(run_unit)
    refs, owner = [], {}
    for unit in units:  # units holding sources come before the units built on them
        after = sorted({owner[s] for s in unit_sources(unit) if s in owner})
        task = remote_unit.options(num_cpus=unit.threads, name=unit_ids(unit)[0])
        refs.append(task.remote(unit, *(refs[i] for i in after)))
        owner.update({run_id: len(refs) - 1 for run_id in unit_ids(unit)})
    units_of = {ref: unit for ref, unit in zip(refs, units)}
    pending = list(refs)
    while pending:
        ready, pending = ray.wait(pending, num_returns=1)
        try:
            outcomes = ray.get(ready[0])
        except ray.exceptions.RayError as error:  # a worker or node died (or its source's did)
            outcomes = [Outcome(run_id, "failed", error=f"Ray task failed: {error}")
                        for run_id in unit_ids(units_of[ready[0]])]
        for outcome in outcomes:
            on_outcome(outcome)


def import_ray():
    """Ray, or an error that says how to get it (it is an optional dependency)."""
    try:
        import ray
    except ImportError as error:
        raise ImportError(
            "backend=ray needs Ray, which is an optional dependency: pip install 'ray[default]' "
            "(or run with backend=local)"
        ) from error
    return ray


def _report(outcomes: list[Outcome], results: dict[str, Outcome], on_outcome: OnOutcome) -> None:
    for outcome in outcomes:
        results[outcome.id] = outcome
        on_outcome(outcome)
