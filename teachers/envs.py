"""Gymnasium registration of the HFO single-agent env with built-in opponents."""

from __future__ import annotations

import gymnasium as gym

from sim.hfo_gym import HFOSingleAgentEnv
from teachers.hfo import Defender, Goalie, StrongOffense

ENV_ID = "touchline/HFO-v0"


def make_hfo_env(offense_agents: int = 1, defense_agents: int = 1, **kwargs) -> HFOSingleAgentEnv:
    """One learning offense player; other offense seats play ``StrongOffense``, the defense the goalie
    and defenders."""
    others = [StrongOffense() for _ in range(offense_agents - 1)]
    others += [Goalie() if k == 0 else Defender() for k in range(defense_agents)]
    return HFOSingleAgentEnv(others, offense_agents=offense_agents, defense_agents=defense_agents, **kwargs)


if ENV_ID not in gym.registry:
    gym.register(ENV_ID, entry_point="teachers.envs:make_hfo_env", max_episode_steps=None)
