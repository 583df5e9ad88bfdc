"""What a running suite prints: one line per finished run and an overall bar with the time left.

The bar counts environment steps rather than runs, because a suite mixes 1e5-frame learning
curves, 5e4-frame transfers and short tests: weighting by steps keeps tqdm's estimate of the
time left honest when the short runs finish first.
"""

from __future__ import annotations

from collections.abc import Sequence

from tqdm import tqdm

from aac_rl.experiments.plan import Ticket
from aac_rl.experiments.worker import Outcome


class SuiteProgress:
    """Called with each :class:`Outcome` as it arrives (the backends' ``on_outcome``)."""

    def __init__(self, tickets: Sequence[Ticket], *, name: str, enabled: bool = True) -> None:
        self._work = {t.id: t.work for t in tickets}
        self.outcomes: list[Outcome] = []
        self._bar = tqdm(total=sum(self._work.values()), desc=name, unit="step",
                         unit_scale=True, disable=not enabled, dynamic_ncols=True)

    def __call__(self, outcome: Outcome) -> None:
        self.outcomes.append(outcome)
        self._bar.update(self._work[outcome.id])
        self._bar.write(self.line(outcome, len(self.outcomes), len(self._work)))

    @staticmethod
    def line(outcome: Outcome, index: int, total: int) -> str:
        width = len(str(total))
        text = f"[{index:>{width}}/{total}] {outcome.status:<7} {outcome.id}"
        if outcome.status == "done":
            text += f"  {outcome.seconds:7.1f} s"
            if "eval/success_rate" in outcome.metrics:
                text += f"  success {outcome.metrics['eval/success_rate']:.2f}"
            if "eval/mean_return" in outcome.metrics:
                text += f"  return {outcome.metrics['eval/mean_return']:.2f}"
        elif outcome.error:
            text += f"  ({outcome.error.strip().splitlines()[-1]})"
        return text

    def close(self) -> None:
        self._bar.close()
