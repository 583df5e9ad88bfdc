"""Where a suite's runs execute: a local process pool, or a Ray cluster.

Neither backend schedules anything itself. Locally, ``concurrent.futures`` runs the tickets whose
source runs have finished in ``jobs`` worker processes (``spawn``-started, as torchrl requires);
on Ray, each run is a task whose arguments include the object references of its source runs, so
Ray's own scheduler orders and places them. Both report every outcome through ``on_outcome`` as
soon as it is known, in completion order.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from aac_rl.experiments.plan import Ticket
from aac_rl.experiments.worker import Outcome, run_job

OnOutcome = Callable[[Outcome], None]


def run_local(tickets: Sequence[Ticket], *, jobs: int, on_outcome: OnOutcome) -> None:
    """Run ``tickets`` (each after the source run it depends on) in ``jobs`` processes."""
    waiting = list(tickets)
    pending_ids = {t.id for t in tickets}
    results: dict[str, Outcome] = {}
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=jobs, mp_context=context) as pool:
        running: dict[Future, Ticket] = {}
        while waiting or running:
            for ticket in list(waiting):
                source = ticket.job.source
                if source in pending_ids and source not in results:
                    continue  # its source run is still to come
                waiting.remove(ticket)
                after = [results[source]] if source in results else []
                if after and not after[0].ok:
                    _report(run_job(ticket, *after), results, on_outcome)
                else:
                    running[pool.submit(run_job, ticket)] = ticket
            if not running:
                break  # sources precede their dependents, so nothing is left waiting
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in finished:
                ticket = running.pop(future)
                try:
                    outcome = future.result()
                except BrokenProcessPool as error:  # a worker died (e.g. killed for memory)
                    outcome = Outcome(ticket.id, "failed", error=f"worker process died: {error}")
                _report(outcome, results, on_outcome)


def run_ray(tickets: Sequence[Ticket], *, address: str | None, on_outcome: OnOutcome) -> None:
    """Run ``tickets`` as Ray tasks, one CPU per worker thread, on the cluster at ``address``."""
    ray = import_ray()
    ray.init(address=address, ignore_reinit_error=True)
    remote_job = ray.remote(run_job)
    refs = {}
    for ticket in tickets:  # sources come before the runs built on them
        source = ticket.job.source
        task = remote_job.options(num_cpus=ticket.threads, name=ticket.id)
        refs[ticket.id] = task.remote(ticket, *([refs[source]] if source in refs else []))
    ids = {ref: run_id for run_id, ref in refs.items()}
    pending = list(refs.values())
    while pending:
        ready, pending = ray.wait(pending, num_returns=1)
        try:
            outcome = ray.get(ready[0])
        except ray.exceptions.RayError as error:  # a worker or node died (or its source's did)
            outcome = Outcome(ids[ready[0]], "failed", error=f"Ray task failed: {error}")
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


def _report(outcome: Outcome, results: dict[str, Outcome], on_outcome: OnOutcome) -> None:
    results[outcome.id] = outcome
    on_outcome(outcome)
