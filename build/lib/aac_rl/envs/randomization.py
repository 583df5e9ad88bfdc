"""Domain randomisation of the peg-in-hole dynamics as a TorchRL ``Transform``.

Before every reset of the base env (``_reset_env_preprocess``), the transform draws this
episode's friction, clearance, hole-noise half-width and F/T noise from a
:class:`RandomizationConfig` and hands them to the task, which writes them into the compiled
model during ``initialize_episode`` (no recompilation). The draws come from the composer
environment's own generator, so ``env.set_seed(s)`` makes the randomised episodes reproducible
along with everything else. What was applied — the true dynamics, including the sampled hole
offset — comes back in every step's ``dr_params`` entry (see
:data:`~aac_rl.envs.task.DR_PARAM_NAMES`), which a privileged critic can read (paper Sec. 3.4).
"""

from __future__ import annotations

import dataclasses

from tensordict import TensorDictBase
from torchrl.envs.transforms import Transform

from aac_rl.envs.composer_env import ComposerWrapper
from aac_rl.envs.config import RandomizationConfig
from aac_rl.envs.task import DYNAMICS_KEYS, PegInHoleTask


class DomainRandomization(Transform):
    """Sample the per-episode dynamics of a peg-in-hole env at every reset.

    Args:
        randomization: exact values or ``(low, high)`` ranges per dynamics parameter;
            ``None`` fields keep the task configuration's value.
    """

    def __init__(self, randomization: RandomizationConfig) -> None:
        super().__init__(in_keys=[], out_keys=[])
        self.randomization = randomization
        self._checked = False

    def _task(self) -> tuple[PegInHoleTask, ComposerWrapper]:
        base = self.parent.base_env if self.parent is not None else None
        if not isinstance(base, ComposerWrapper) or not isinstance(base.task, PegInHoleTask):
            raise TypeError("DomainRandomization needs a peg-in-hole env (aac_rl.envs.make_env)")
        if not self._checked:
            self.randomization.check_against(base.task.config)
            self._checked = True
        return base.task, base

    def _reset_env_preprocess(self, tensordict: TensorDictBase | None) -> TensorDictBase | None:
        task, base = self._task()
        rng = base.composer_env.random_state
        overrides: dict[str, float] = {}
        for key in DYNAMICS_KEYS:
            spec = getattr(self.randomization, key)
            if spec is None:
                continue
            overrides[key] = (float(spec) if isinstance(spec, (int, float))
                              else float(rng.uniform(spec[0], spec[1])))
        task.dynamics_overrides = overrides
        return tensordict

    def __repr__(self) -> str:
        fields = ", ".join(f"{f.name}={getattr(self.randomization, f.name)!r}"
                           for f in dataclasses.fields(self.randomization))
        return f"{type(self).__name__}({fields})"
