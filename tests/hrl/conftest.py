import pytest
import torch
from torchrl.envs import GymEnv

from aac_rl.hrl import AdInfoHRLConfig, make_adinfohrl_agent


@pytest.fixture(scope="module")
def pendulum():
    return GymEnv("Pendulum-v1")


@pytest.fixture
def tiny_agent(pendulum):
    """An adInfoHRL agent with 32-unit networks on Pendulum; ``tiny_agent(num_options)``."""

    def make(num_options: int):
        torch.manual_seed(0)
        config = AdInfoHRLConfig(
            num_options=num_options, hidden_sizes=(32, 32), option_hidden_sizes=(32, 32)
        )
        return make_adinfohrl_agent(config, pendulum)

    return make
