"""HFO as a PettingZoo ``ParallelEnv``: ``hfo_v0.parallel_env(offense_agents=1, defense_agents=1)``.

A thin view over ``sim.hfo.HFOGame`` (the same engine, no second physics). Every player is an
agent; one call to ``step`` is one 100 ms cycle; an episode is one HFO trial.

## Agents
``offense_1 .. offense_m`` then ``defense_1 .. defense_n``; ``defense_1`` is the goalie.

## Action space
``Tuple(Discrete(6), Box([-100, -180], [100, 180]))``: the action type (0 DASH, 1 TURN, 2 TACKLE,
3 KICK, 4 CATCH, 5 NOOP) and its parameters ``(power, direction)``. ``power`` is used by DASH and
KICK; ``direction`` (degrees, relative to the body) by DASH, KICK, TACKLE and CATCH, and is the turn
moment of TURN. A plain ``(type, power, direction)`` triple is accepted too. Out-of-range values
are clipped; unreadable actions become NOOP and are reported in ``infos[agent]["invalid_action"]``.

## Observation space
``Box(-1, 1, (58 + 9T + 9O + 1,), float32)``: HFO's low-level features from the agent's own
perspective (docs/OBSERVATIONS.md), or with ``features="high"`` HFO's high-level set
``Box(-2, 1, (10 + 6T + 3O + 2,))`` (-2 = invalid). ``fullstate=True`` removes perception noise and
the view cone.

## Rewards
None by default (all zeros), as in HFO. ``reward="goal"``: +1 to the offense and -1 to the defense
on a GOAL, the reverse on CAPTURED_BY_DEFENSE. ``reward="shaped"``: Hausknecht & Stone's (2016)
shaped reward for each offense player: the decrease in its distance to the ball, +1 on its first
kickable cycle of the trial, 3 x the decrease in the ball's distance to the goal centre, +5 on a
goal; the defense gets the negative of the offense mean.

## Episode end
Every agent terminates together on GOAL, CAPTURED_BY_DEFENSE or OUT_OF_BOUNDS, and is truncated on
OUT_OF_TIME; ``infos[agent]["status"]`` names the outcome. ``reset`` starts the next trial.

## Arguments
``offense_agents``, ``defense_agents``, ``features`` ("low"/"high"), ``fullstate``,
``deterministic``, ``frames_per_trial``, ``untouched_time``, ``offense_on_ball``, ball ranges (any
``HFOConfig`` field), ``reward``, ``render_mode`` (None or "rgb_array"), ``params``
(``ServerParams``).

## Seeding
``reset(seed=s)`` plays trial 0 of seed ``s``; each later ``reset()`` the next trial of that seed,
placed by the same ``sim.trial.TrialLoop`` that ``sim.hfo.run_trials`` uses, so the env and the fast
loop give the same trials (``infos[agent]["trial_seed"]`` is the seed to reset a policy of seat
``k`` with, plus ``k``, as the loop does).

## Version history
- v0: first release.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from sim.actions import NUM_ACTION_TYPES
from sim.geometry import PITCH
from sim.hfo import HFOConfig, HFOGame, Outcome
from sim.params import ServerParams
from sim.trial import TrialLoop

REWARDS = ("none", "goal", "shaped")


class HFOParallelEnv(ParallelEnv):
    metadata = {"name": "hfo_v0", "render_modes": ["rgb_array"], "render_fps": 10, "is_parallelizable": True}

    def __init__(
        self,
        offense_agents: int = 1,
        defense_agents: int = 1,
        *,
        reward: str = "none",
        render_mode: str | None = None,
        params: ServerParams | None = None,
        **config,
    ):
        if reward not in REWARDS:
            raise ValueError(f"reward must be one of {REWARDS}, got {reward!r}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.config = HFOConfig(offense=offense_agents, defense=defense_agents, **config)
        self.loop = TrialLoop(HFOGame(self.config, params))
        self.game = self.loop.game
        self.reward_name = reward
        self.render_mode = render_mode
        self.possible_agents = [f"{spec.team}_{spec.unum}" for spec in self.game.specs]
        self.agents: list[str] = []
        self._seed = int(np.random.SeedSequence().entropy % (2**31))
        self._trial = 0

    @functools.cache  # noqa: B019 - spaces must be the same object on every call
    def observation_space(self, agent: str) -> spaces.Box:
        spec = self.game.specs[self.possible_agents.index(agent)]
        low = -1.0 if self.config.features == "low" else -2.0
        return spaces.Box(low, 1.0, (spec.observation_size,), dtype=np.float32)

    @functools.cache  # noqa: B019
    def action_space(self, agent: str) -> spaces.Tuple:
        return spaces.Tuple(
            (
                spaces.Discrete(NUM_ACTION_TYPES),
                spaces.Box(
                    np.array([-100.0, -180.0], np.float32), np.array([100.0, 180.0], np.float32), dtype=np.float32
                ),
            )
        )

    def reset(self, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            self._seed, self._trial = int(seed), 0
        self.current_seed, observations = self.loop.begin(self._trial, run_seed=self._seed)
        self._trial += 1
        self.agents = list(self.possible_agents)
        self._touched = [False] * self.config.num_players
        self._shaping_state = self._distances()
        infos = {agent: {"status": Outcome.IN_GAME.name, "trial_seed": self.current_seed} for agent in self.agents}
        return self._wrap(observations), infos

    def step(self, actions: dict):
        if not self.agents:
            raise RuntimeError("the trial is over: call reset()")
        commands = []
        for agent in self.possible_agents:
            action = actions.get(agent)
            if action is None:
                commands.append((NUM_ACTION_TYPES - 1, 0.0, 0.0))
            elif isinstance(action, tuple) and len(action) == 2:
                kind, parameters = action
                parameters = np.asarray(parameters, dtype=np.float64).ravel()
                commands.append((kind, *(parameters.tolist() + [0.0, 0.0])[:2]))
            else:
                commands.append(action)
        result = self.loop.step(commands)
        status = result.status
        rewards = self._rewards(status)
        done = status != Outcome.IN_GAME
        truncated = status == Outcome.OUT_OF_TIME
        terminations = {agent: done and not truncated for agent in self.agents}
        truncations = {agent: truncated for agent in self.agents}
        infos = {
            agent: {"status": status.name, "cycle": self.game.cycle, "invalid_action": self.game.last_invalid[index]}
            for index, agent in enumerate(self.possible_agents)
        }
        observations = self._wrap(result.observations)
        if done:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from sim.render import render_pitch  # imported only when drawing

        return render_pitch(self.game.world, self.config.offense)

    def close(self):
        pass

    # -- helpers ---------------------------------------------------------------------------------------
    def _wrap(self, observations):
        return {
            agent: observation.astype(np.float32)
            for agent, observation in zip(self.possible_agents, observations, strict=True)
        }

    def _distances(self):
        world = self.game.world
        ball = world.position[0]
        to_ball = np.hypot(*(world.position[1:] - ball).T)
        to_goal = math.hypot(PITCH.half_length - ball[0], ball[1])
        return to_ball, to_goal

    def _rewards(self, status: Outcome) -> dict:
        values = np.zeros(self.config.num_players)
        offense = self.config.offense
        if self.reward_name == "goal":
            sign = {Outcome.GOAL: 1.0, Outcome.CAPTURED_BY_DEFENSE: -1.0}.get(status, 0.0)
            values[:offense], values[offense:] = sign, -sign
        elif self.reward_name == "shaped":
            to_ball, to_goal = self._distances()
            previous_ball, previous_goal = self._shaping_state
            kickable = self.game.world.kickable()
            for index in range(offense):
                values[index] = previous_ball[index] - to_ball[index] + 3.0 * (previous_goal - to_goal)
                if kickable[index] and not self._touched[index]:
                    self._touched[index] = True
                    values[index] += 1.0
                if status == Outcome.GOAL:
                    values[index] += 5.0
            values[offense:] = -values[:offense].mean()
            self._shaping_state = (to_ball, to_goal)
        return {agent: float(values[index]) for index, agent in enumerate(self.possible_agents) if agent in self.agents}


def parallel_env(**kwargs) -> HFOParallelEnv:
    return HFOParallelEnv(**kwargs)


env = parallel_env
