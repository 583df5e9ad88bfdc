"""The Cartesian end effector behaves as before the robot-agnostic refactor of the task.

The numbers were produced by the code before ``aac_rl.envs.robots`` existed (task-owned servo
target); after the refactor the same rollouts were also compared bit for bit (observations,
rewards, info) in a scratch run. Tolerances are loose enough for another CPU, tight enough to
catch any change of behaviour.
"""

import numpy as np
import pytest

from aac_rl.envs import PegInHoleConfig, ScriptedInsertion, make_env

FINGERPRINTS = [
    (dict(), 31,
     [-0.5171, 0.3849, -40.7165, 0.0646, 0.1572, 0.0944, 0.0044, -0.0022, -0.9813, -0.0001,
      -0.0001, -0.0], -544.164, -2.155),
    (dict(n_pegs=3, friction=1.0, ft_noise_n=0.3, ft_filter_window=5,
          action_mode="residual_force"), 29,
     [-0.5325, 0.3412, -40.9234, -0.1496, 0.0673, -0.1156, -0.0893, 0.1943, -2.1696, 0.0272,
      0.0014, 0.0091], -565.854, -1.945),
]


@pytest.mark.parametrize(("overrides", "steps", "last", "total", "ret"), FINGERPRINTS)
def test_scripted_rollout_matches_the_pre_refactor_fingerprint(overrides, steps, last, total,
                                                                ret):
    config = PegInHoleConfig(**overrides)
    td = make_env(config, seed=7).rollout(200, policy=ScriptedInsertion(config))
    obs = td["next", "observation"].numpy().astype(np.float64)
    assert td.shape[0] == steps
    np.testing.assert_allclose(obs[-1], last, atol=2e-4)
    assert obs.sum() == pytest.approx(total, abs=5e-3)
    assert float(td["next", "reward"].sum()) == pytest.approx(ret, abs=1e-4)
