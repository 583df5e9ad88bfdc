"""``aac-rl suite``: plan a suite, skip what is finished, run the rest, report as it goes."""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from aac_rl.experiments.archive import keep_run
from aac_rl.experiments.backends import import_ray, run_local, run_ray
from aac_rl.experiments.manifest import write_manifest
from aac_rl.experiments.plan import Ticket, plan
from aac_rl.experiments.populations import Population, group_populations
from aac_rl.experiments.progress import SuiteProgress
from aac_rl.experiments.spec import SuiteConfig, SuiteSpec
from aac_rl.experiments.worker import Outcome
from aac_rl.train.checkpoint import delete_checkpoint

ERROR_LOG_NAME = "error.log"


@dataclass(frozen=True)
class SuiteResult:
    tickets: list[Ticket]
    outcomes: list[Outcome]
    """One per ticket, in completion order; finished runs found on disk are ``skipped``."""
    seconds: float

    @property
    def failed(self) -> list[Outcome]:
        return [o for o in self.outcomes if not o.ok]


def run_suite(spec: SuiteSpec, config: SuiteConfig, *, progress: bool = True) -> SuiteResult:
    """Run every unfinished run of ``spec`` under ``config.output_dir``."""
    if config.backend == "ray":
        import_ray()  # a missing optional dependency fails before any work
    suite_dir = Path(config.output_dir)
    results_dir = None if config.results_dir is None else Path(config.results_dir)
    tickets = plan(spec, suite_dir, threads=config.threads_per_job, results_dir=results_dir)
    states = Counter(t.state for t in tickets)
    kept = f" (results kept in {results_dir})" if results_dir is not None else ""
    print(f"suite {spec.name} in {suite_dir}{kept}: {len(tickets)} runs: "
          f"{states['done']} finished, {states['resume']} to resume, {states['new']} to start "
          f"({config.backend}, {config.jobs} at a time)")
    if config.dry_run:
        for ticket in tickets:
            where = "  (in the results folder only)" if ticket.weights == ticket.kept else ""
            print(f"  {ticket.state:<6} {ticket.id}  ({ticket.work} steps){where}")
        return SuiteResult(tickets, [], 0.0)

    write_manifest(spec, suite_dir)
    start = time.perf_counter()
    sources = {t.job.source for t in tickets if t.job.source is not None}
    done = [t for t in tickets if t.state == "done"]
    if results_dir is not None:
        write_manifest(spec, results_dir)
        for ticket in done:  # finished before the results folder had them
            keep_run(ticket, with_weights=ticket.id in sources)
    skipped = [Outcome(t.id, "skipped") for t in done]
    todo = [t for t in tickets if t.state != "done"]
    bar = SuiteProgress(todo, name=spec.name, enabled=progress and bool(todo))
    by_id = {t.id: t for t in tickets}
    units = group_populations(todo, config.population_size)
    population_of = {run_id: unit for unit in units if isinstance(unit, Population)
                     for run_id in unit.ids}
    finished: set[str] = set()

    def on_outcome(outcome: Outcome) -> None:
        ticket = by_id[outcome.id]
        log = Path(ticket.path) / ERROR_LOG_NAME
        if outcome.status == "failed":  # written at once: a suite may run for days
            log.parent.mkdir(parents=True, exist_ok=True)
            log.write_text(outcome.error)
        elif outcome.ok:
            log.unlink(missing_ok=True)  # an earlier attempt's
            keep_run(ticket, with_weights=ticket.id in sources)  # at once, like the log
            finished.add(outcome.id)
            if not config.keep_checkpoints:
                _delete_resume_state(ticket, population_of.get(outcome.id), finished)
        bar(outcome)

    try:
        if config.backend == "ray":
            run_ray(units, address=config.ray_address,
                    num_cpus=config.jobs * config.threads_per_job, on_outcome=on_outcome)
        else:
            run_local(units, jobs=config.jobs, on_outcome=on_outcome)
    finally:
        bar.close()
    result = SuiteResult(tickets, skipped + bar.outcomes, time.perf_counter() - start)
    counts = Counter(o.status for o in result.outcomes)
    print(f"suite {spec.name}: " + ", ".join(f"{n} {s}" for s, n in sorted(counts.items()))
          + f" in {result.seconds:.0f} s")
    for outcome in result.failed:
        where = Path(by_id[outcome.id].path) / ERROR_LOG_NAME
        print(f"  {outcome.status}: {outcome.id}" + (f" (see {where})"
                                                     if outcome.status == "failed" else ""))
    return result


def _delete_resume_state(ticket: Ticket, population: Population | None,
                         finished: set[str]) -> None:
    """``keep_checkpoints=false``: delete a finished run's checkpoint, and its population's
    checkpoint and replay buffer once every member has finished."""
    delete_checkpoint(Path(ticket.path))
    if population is not None and population.checkpoint_name is not None and all(
            run_id in finished for run_id in population.ids):
        delete_checkpoint(population.path, population.checkpoint_name)
