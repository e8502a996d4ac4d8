"""The one place that registers Touchline's Gymnasium ids (``import teachers`` runs it).

- ``touchline/HFO-v0``: one learning offense player (``sim.hfo_gym.HFOSingleAgentEnv``) against
  this package's goalie (``teachers.make("goalie")``, agent2d's) and defenders (``sim`` knows no
  policies, so they are supplied here), with HFO's low-level actions as a ``Tuple``;
  ``touchline/HFOBox-v0``: the same with the actions as one normalised ``Box``
  (``action_set="low_box"``), which Stable-Baselines3 takes (docs/ENVS.md); ``touchline/HFOHigh-v0``:
  HFO's high-level actions as a ``Discrete`` (``action_set="high"``: MOVE, SHOOT, DRIBBLE, NOOP, then
  PASS to each teammate); ``touchline/HFOMid-v0``: HFO's mid-level actions (``action_set="mid"``:
  KICK_TO, MOVE_TO, DRIBBLE_TO, INTERCEPT with HFO's parameters);
- the navigation arenas of ``sim.arenas.ENV_IDS`` (``touchline/Grid-v0``, ``touchline/RoomFlag-v0``,
  ...), whose envs need no policy.

``soccer_env(opponent="formation")`` is ``sim.soccer_v0`` (full matches in PettingZoo) with one side
played by a team of ``teachers.teams`` named here (nothing registered).

``gymnasium.make("teachers:touchline/Grid-v0")`` imports this package on demand.
"""

from __future__ import annotations

import gymnasium as gym

from sim.arenas import ENV_IDS
from sim.hfo_gym import HFOSingleAgentEnv
from teachers.goalie import Agent2dGoalie
from teachers.hfo import Defender, StrongOffense

ENV_ID = "touchline/HFO-v0"
#: every HFO id and the arguments it adds to ``make_hfo_env``'s
HFO_IDS = {
    ENV_ID: {},
    "touchline/HFOBox-v0": {"action_set": "low_box"},
    "touchline/HFOHigh-v0": {"action_set": "high"},
    "touchline/HFOMid-v0": {"action_set": "mid"},
}


def make_hfo_env(offense_agents: int = 1, defense_agents: int = 1, **kwargs) -> HFOSingleAgentEnv:
    """One learning offense player; other offense seats play ``StrongOffense``, the defense agent2d's
    goalie (``teachers.goalie.Agent2dGoalie``, ``teachers.make("goalie")``) and defenders."""
    others = [StrongOffense() for _ in range(offense_agents - 1)]
    others += [Agent2dGoalie() if k == 0 else Defender() for k in range(defense_agents)]
    return HFOSingleAgentEnv(others, offense_agents=offense_agents, defense_agents=defense_agents, **kwargs)


def soccer_env(opponent="formation", *, parallel: bool = False, **kwargs):
    """``sim.soccer_v0``'s AEC env (``parallel=True``: the parallel one) with ``opponent`` a team of
    ``teachers.teams.TEAMS`` by name (or a team object) playing ``opponent_side`` ("right")."""
    from sim import soccer_v0
    from teachers.teams import make_team  # imported on demand: ``import teachers`` stays light

    team = make_team(opponent) if isinstance(opponent, str) else opponent
    return (soccer_v0.parallel_env if parallel else soccer_v0.env)(opponent=team, **kwargs)


def register() -> None:
    """Register every id (once; a second call changes nothing)."""
    for env_id, kwargs in HFO_IDS.items():
        if env_id not in gym.registry:
            gym.register(env_id, entry_point="teachers.envs:make_hfo_env", kwargs=kwargs, max_episode_steps=None)
    for env_id, (cls, kwargs) in ENV_IDS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=f"sim.arenas.envs:{cls}", kwargs=kwargs)


register()
