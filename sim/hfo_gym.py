"""HFO as a single-agent Gymnasium env: one offense player against policies in the other seats.

Registered by ``import teachers`` (which supplies the built-in goalie, agent2d's, and defenders;
``sim`` itself knows no policies, so they are injected here) as ``touchline/HFO-v0`` (the low-level
``Tuple`` action set), ``touchline/HFOBox-v0`` (the same set as a normalised ``Box``, for
Stable-Baselines3), ``touchline/HFOHigh-v0`` (HFO's high-level set as a ``Discrete``) and
``touchline/HFOMid-v0`` (HFO's mid-level set). docs/ENVS.md shows them with SB3 and PettingZoo.

## Action space
``action_set="low"``: ``Tuple(Discrete(6), Box([-100, -180], [100, 180]))`` as in ``sim.hfo_v0``:
type (0 DASH, 1 TURN, 2 TACKLE, 3 KICK, 4 CATCH, 5 NOOP) and ``(power, direction)``.
``action_set="low_box"``: ``Box(-1, 1, (8,), float32)``, six type scores (the highest is played),
then power / 100 and direction / 180.
``action_set="high"``: ``Discrete(4 + T)``: 0 MOVE, 1 SHOOT, 2 DRIBBLE, 3 NOOP, then PASS to each
teammate (``sim.highlevel``; each played as one low-level command per cycle, from the player's view).
``action_set="mid"``: ``Tuple(Discrete(4), Box([-1, -1, 0], [1, 1, 3]))``: 0 KICK_TO, 1 MOVE_TO,
2 DRIBBLE_TO, 3 INTERCEPT, with HFO's normalised target ``(x, y)`` and KICK_TO's speed (``sim.hfo_v0``).

## Observation space
The controlled player's HFO low-level vector, ``Box(-1, 1, (58 + 9T + 9O + 1,), float32)``.

## Rewards
``reward="shaped"`` (default; Hausknecht & Stone 2016), ``"goal"`` (+1 GOAL, -1
CAPTURED_BY_DEFENSE) or ``"none"`` (all zeros, as HFO), as documented in ``sim.hfo_v0``.

## Episode end
Terminated on GOAL, CAPTURED_BY_DEFENSE, OUT_OF_BOUNDS; truncated on OUT_OF_TIME.
``info["outcome"]`` names the outcome (``IN_GAME`` until the end) and ``info["is_success"]`` is
True on the last step of a trial that ended in a GOAL (SB3 logs it as the success rate).

## Arguments
``others``: one policy per other seat (other offense players first, then the defense; the first
defender is the goalie); ``action_set``; any ``HFOConfig`` field; ``reward``. The other seats play
under the trial rule of ``sim.trial`` (the env's ``TrialLoop``): each is reset with the trial's
seed plus its seat index, acts on its float64 observation, and a policy that raises plays NOOP,
counted as an invalid action, as in ``sim.hfo.run_trials``.

## Version history
- v0: first release. Since then: ``action_set="low_box"``, ``"high"`` and ``"mid"``, the shaped reward by
  default (it was none), ``info["outcome"]`` (it was ``"status"``), ``info["is_success"]``, and agent2d's
  goalie in the registered ids (it was ``teachers.hfo.Goalie``, now ``teachers.make("simple_goalie")``).
"""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym

from sim.hfo_v0 import HFOParallelEnv
from sim.policy import Policy


class HFOSingleAgentEnv(gym.Env):
    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        others: Sequence[Policy],
        *,
        offense_agents: int = 1,
        defense_agents: int = 1,
        action_set: str = "low",
        reward: str = "shaped",
        render_mode: str | None = None,
        **config,
    ):
        self.parallel = HFOParallelEnv(
            offense_agents, defense_agents, action_set=action_set, reward=reward, render_mode=render_mode, **config
        )
        if len(others) != len(self.parallel.possible_agents) - 1:
            raise ValueError(f"need {len(self.parallel.possible_agents) - 1} other policies, got {len(others)}")
        self.me = self.parallel.possible_agents[0]
        self.others = dict(zip(self.parallel.possible_agents[1:], others, strict=True))
        self.observation_space = self.parallel.observation_space(self.me)
        self.action_space = self.parallel.action_space(self.me)
        self.render_mode = render_mode

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        observations, infos = self.parallel.reset(seed=seed, options=options)
        loop = self.parallel.loop
        for index, policy in enumerate(self.others.values(), start=1):
            loop.reset_policy(policy, index)
        return observations[self.me], infos[self.me]

    def step(self, action):
        loop = self.parallel.loop
        actions = {
            agent: loop.act(policy, loop.observations[index])
            for index, (agent, policy) in enumerate(self.others.items(), start=1)
        }
        actions[self.me] = action
        observations, rewards, terminations, truncations, infos = self.parallel.step(actions)
        return (
            observations[self.me],
            rewards.get(self.me, 0.0),
            terminations[self.me],
            truncations[self.me],
            infos[self.me],
        )

    def render(self):
        return self.parallel.render()
