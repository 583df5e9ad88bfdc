"""Domain randomisation of the peg-in-hole dynamics as a TorchRL ``Transform``.

Before every reset of the base env (``_reset_env_preprocess``), the transform draws this
episode's friction, clearance, hole-noise half-width and F/T noise from a
:class:`RandomizationConfig` and hands them to the task, which writes them into the compiled
model during ``initialize_episode`` (no recompilation). The draws come from the composer
environment's own generator, so ``env.set_seed(s)`` makes the randomised episodes reproducible
along with everything else. What was applied — the true dynamics, including the sampled hole
offset — comes back in every step's ``dr_params`` entry (see
:data:`~aac_rl.envs.task.DR_PARAM_NAMES`), which a privileged critic can read (paper Sec. 3.4).

On a :class:`~aac_rl.envs.batched.BatchedPegInHoleEnv` the same transform draws per member: for
every member the reset resets (its ``"_reset"`` mask), from that member's own generator, exactly
the draws the single env of that member's seed makes.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from tensordict import TensorDictBase
from torchrl.envs.transforms import Transform

from aac_rl.envs.batched import BatchedPegInHoleEnv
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

    def _resetting(self, tensordict: TensorDictBase | None
                   ) -> list[tuple[PegInHoleTask, np.random.RandomState]]:
        """(task, generator) of every env the coming reset resets."""
        base = self.parent.base_env if self.parent is not None else None
        if isinstance(base, BatchedPegInHoleEnv):
            config = base.config
            envs = [base.members[i] for i in base.resetting_members(tensordict)]
        elif isinstance(base, ComposerWrapper) and isinstance(base.task, PegInHoleTask):
            config = base.task.config
            envs = [base.composer_env]
        else:
            raise TypeError("DomainRandomization needs a peg-in-hole env (aac_rl.envs.make_env "
                            "or make_batched_env)")
        if not self._checked:
            self.randomization.check_against(config)
            self._checked = True
        return [(env.task, env.random_state) for env in envs]

    def _reset_env_preprocess(self, tensordict: TensorDictBase | None) -> TensorDictBase | None:
        for task, rng in self._resetting(tensordict):
            task.dynamics_overrides = self._draw(rng)
        return tensordict

    def _draw(self, rng: np.random.RandomState) -> dict[str, float]:
        """One episode's dynamics: exact values as given, ranges drawn in DYNAMICS_KEYS order."""
        overrides: dict[str, float] = {}
        for key in DYNAMICS_KEYS:
            spec = getattr(self.randomization, key)
            if spec is None:
                continue
            overrides[key] = (float(spec) if isinstance(spec, (int, float))
                              else float(rng.uniform(spec[0], spec[1])))
        return overrides

    def __repr__(self) -> str:
        fields = ", ".join(f"{f.name}={getattr(self.randomization, f.name)!r}"
                           for f in dataclasses.fields(self.randomization))
        return f"{type(self).__name__}({fields})"
