"""Networks and agent builders (DDPG, TD3, AAC)."""

from aac_rl.agents.base import Agent
from aac_rl.agents.networks import make_actor, make_critic

__all__ = ["Agent", "make_actor", "make_critic"]
