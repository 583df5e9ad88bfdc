"""Networks and agent builders (DDPG, TD3, AAC)."""

from aac_rl.agents.actor_critic import ActorCriticAgent, make_actor_critic_agent
from aac_rl.agents.base import Agent, PopulationAgent
from aac_rl.agents.builders import (
    make_adam,
    make_exploration_module,
    make_loss_module,
    make_networks,
    make_optimizers,
    make_target_updater,
)
from aac_rl.agents.config import ActorCriticConfig
from aac_rl.agents.networks import make_actor, make_critic

__all__ = [
    "ActorCriticAgent",
    "ActorCriticConfig",
    "Agent",
    "PopulationAgent",
    "make_actor",
    "make_actor_critic_agent",
    "make_critic",
    "make_exploration_module",
    "make_loss_module",
    "make_networks",
    "make_adam",
    "make_optimizers",
    "make_target_updater",
]
