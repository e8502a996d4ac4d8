"""HFO in PettingZoo: ``hfo_v0.env()`` (AEC), ``hfo_v0.parallel_env()`` (``ParallelEnv``), ``hfo_v0.raw_env()``.

A thin view over ``sim.hfo.HFOGame`` (the same engine, no second physics). Every player is an
agent; one call to ``step`` is one 100 ms cycle; an episode is one HFO trial. The parallel env is
the native one; ``env()`` is it converted by PettingZoo's ``parallel_to_aec`` (``raw_env()``
without the ``OrderEnforcingWrapper``), so every agent acts in turn and the cycle runs when the
last one has.

## Agents
``offense_1 .. offense_m`` then ``defense_1 .. defense_n``; ``defense_1`` is the goalie.

## Action space
``action_set="low"`` (default), HFO's low-level set: ``Tuple(Discrete(6), Box([-100, -180], [100,
180]))``, the action type (0 DASH, 1 TURN, 2 TACKLE, 3 KICK, 4 CATCH, 5 NOOP) and its parameters
``(power, direction)``. ``power`` is used by DASH and KICK; ``direction`` (degrees, relative to the
body) by DASH, KICK, TACKLE and CATCH, and is the turn moment of TURN. A plain ``(type, power,
direction)`` triple is accepted too.

``action_set="low_box"``, the same set as one normalised ``Box(-1, 1, (8,), float32)``, which
Stable-Baselines3 takes: ``a[0:6]`` score the six types (the highest is played, as in Hausknecht &
Stone 2016), ``power = 100 a[6]``, ``direction = 180 a[7]``.

``action_set="high"``, HFO's high-level set (``sim.highlevel``): ``Discrete(k)`` per agent, the
indices of ``high_level_actions[agent]`` (``sim.highlevel.discrete_actions``). Offense: 0 MOVE, 1
SHOOT, 2 DRIBBLE, 3 NOOP, then PASS to each teammate by uniform number (``k = 4 + T``); defense: 0
MOVE, 1 REDUCE_ANGLE_TO_GOAL, 2 DEFEND_GOAL, 3 GO_TO_BALL, 4 REORIENT, 5 CATCH, 6 NOOP, then
MARK_PLAYER of each opponent (``k = 7 + O``). Each cycle the agent's ``sim.highlevel.Controller``
plays its choice as one low-level command, decided from the agent's own low-level features (a
defender's also from what it believes of the other players: its vector lists no attacker). A
``HighLevelAction`` of the agent's set is accepted too, and a low-level ``sim.actions.Action`` is
played as it is (the Gymnasium env's other seats are policies that return them).

``action_set="mid"``, HFO's mid-level set (``sim.highlevel.MidLevelAction``): ``Tuple(Discrete(4),
Box([-1, -1, 0], [1, 1, 3]))``, the type (0 KICK_TO, 1 MOVE_TO, 2 DRIBBLE_TO, 3 INTERCEPT) and HFO's
parameters ``(x, y, speed)``: the target in HFO's normalised coordinates (x over the attacked half
and 10% more each side, y over the width and 10% more, ``sim.highlevel.mid_level_point``) and
KICK_TO's first ball speed in m/cycle; a type ignores the parameters it does not take. Each is played
by the agent's controller as one low-level command per cycle, as the high-level set is. A
``MidLevelAction`` is accepted too, and a low-level ``sim.actions.Action`` is played as it is.

Out-of-range values are clipped; unreadable actions (a non-finite value, a wrong shape) become
NOOP and are reported in ``infos[agent]["invalid_action"]``.

## Observation space
``Box(-1, 1, (58 + 9T + 9O + 1,), float32)``: HFO's low-level features from the agent's own
perspective (docs/OBSERVATIONS.md), or with ``features="high"`` HFO's high-level set
``Box(-2, 1, (10 + 6T + 3O + 2,))`` (-2 = invalid). ``fullstate=True`` removes perception noise and
the view cone. ``observation_spaces`` and ``action_spaces`` are dicts of them by agent.

## State
``state()``: the true global state, ``state_space = Box(-1, 1, (4 + 7n,), float32)`` for n players:
the ball's position and velocity, then per player (seat order) position, velocity, cosine and sine
of the body angle and stamina. Positions are divided by 60 m (x) and 40 m (y), velocities by the
object's maximum speed, stamina by its maximum; each is clipped to [-1, 1].

## Rewards
``reward="shaped"`` (default): Hausknecht & Stone's (2016) shaped reward for each offense player:
the decrease in its distance to the ball, +1 on its first kickable cycle of the trial, 3 x the
decrease in the ball's distance to the goal centre, +5 on a goal; the defense gets the negative of
the offense mean. ``reward="goal"``: +1 to the offense and -1 to the defense on a GOAL, the reverse
on CAPTURED_BY_DEFENSE. ``reward="none"``: all zeros, as HFO itself.

## Episode end
Every agent terminates together on GOAL, CAPTURED_BY_DEFENSE or OUT_OF_BOUNDS, and is truncated on
OUT_OF_TIME. ``infos[agent]["outcome"]`` names the outcome (``IN_GAME`` until then) and
``infos[agent]["is_success"]`` is True at the end of a trial the agent's team won: a GOAL for the
offense, any other outcome for the defense. ``reset`` starts the next trial.

## Arguments
``offense_agents``, ``defense_agents``, ``action_set`` ("low"/"low_box"/"high"/"mid"), ``features``
("low"/"high"), ``fullstate``, ``deterministic``, ``frames_per_trial``, ``untouched_time``,
``offense_on_ball``, ball ranges (any ``HFOConfig`` field), ``reward``, ``render_mode`` (None or
"rgb_array"), ``params`` (``ServerParams``).

## Seeding
``reset(seed=s)`` plays trial 0 of seed ``s``; each later ``reset()`` the next trial of that seed,
placed by the same ``sim.trial.TrialLoop`` that ``sim.hfo.run_trials`` uses, so the env and the fast
loop give the same trials (``infos[agent]["trial_seed"]`` is the seed to reset a policy of seat
``k`` with, plus ``k``, as the loop does).

## Copies
The env pickles and deep-copies (the pymunk space is rebuilt in the copy), mid-trial too: a copy
plays on exactly as the original would, and a copy of a seeded env plays that seed's trials. An
env that was never reset has no seed yet, so each copy draws its own at its first ``reset()``
(SuperSuit's ``concat_vec_envs_v1`` copies such an env; ``reset(seed=s)`` on the vector env seeds
copy ``i`` with ``s + i``).

## Version history
- v0: first release. Since then: ``env()`` is the AEC env (it was the parallel one), ``raw_env``,
  ``state()``, ``action_set="low_box"``, ``"high"`` and ``"mid"``, the shaped reward by default (it
  was none), the outcome in ``infos[agent]["outcome"]`` (it was ``"status"``) and ``is_success``.
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec_wrapper
from pettingzoo.utils.wrappers import OrderEnforcingWrapper

from sim.actions import NUM_ACTION_TYPES, Action, InvalidAction
from sim.geometry import PITCH
from sim.hfo import HFOConfig, HFOGame, Outcome
from sim.highlevel import (
    HighLevelAction,
    MidLevelAction,
    MidLevelType,
    discrete_actions,
)
from sim.params import ServerParams
from sim.trial import TrialLoop

REWARDS = ("shaped", "goal", "none")
ACTION_SETS = ("low", "low_box", "high", "mid")
#: the scales of ``state()``: metres of x and y
STATE_SCALE = (60.0, 40.0)


class HFOParallelEnv(ParallelEnv):
    metadata = {"name": "hfo_v0", "render_modes": ["rgb_array"], "render_fps": 10, "is_parallelizable": True}

    def __init__(
        self,
        offense_agents: int = 1,
        defense_agents: int = 1,
        *,
        action_set: str = "low",
        reward: str = "shaped",
        render_mode: str | None = None,
        params: ServerParams | None = None,
        **config,
    ):
        if action_set not in ACTION_SETS:
            raise ValueError(f"action_set must be one of {ACTION_SETS}, got {action_set!r}")
        if reward not in REWARDS:
            raise ValueError(f"reward must be one of {REWARDS}, got {reward!r}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.config = HFOConfig(offense=offense_agents, defense=defense_agents, **config)
        self.loop = TrialLoop(HFOGame(self.config, params))
        self.game = self.loop.game
        self.action_set = action_set
        self.reward_name = reward
        self.render_mode = render_mode
        self.possible_agents = [f"{spec.team}_{spec.unum}" for spec in self.game.specs]
        self.agents: list[str] = []
        low = -1.0 if self.config.features == "low" else -2.0
        self.observation_spaces = {
            agent: spaces.Box(low, 1.0, (spec.observation_size,), dtype=np.float32)
            for agent, spec in zip(self.possible_agents, self.game.specs, strict=True)
        }
        #: with ``action_set="high"``: each agent's high-level actions (its ``Discrete`` space's
        #: meanings) and the controllers that play them
        self.high_level_actions = {
            agent: discrete_actions(spec) for agent, spec in zip(self.possible_agents, self.game.specs, strict=True)
        }
        self.action_spaces = {
            agent: _action_space(action_set, len(self.high_level_actions[agent])) for agent in self.possible_agents
        }
        self.state_space = spaces.Box(-1.0, 1.0, (4 + 7 * self.config.num_players,), dtype=np.float32)
        self._seed: int | None = None  # drawn at the first reset without a seed
        self._trial = 0

    def observation_space(self, agent: str) -> spaces.Box:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        return self.action_spaces[agent]

    def reset(self, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            self._seed, self._trial = int(seed), 0
        elif self._seed is None:
            self._seed = int(np.random.SeedSequence().entropy % (2**31))
        self.current_seed, observations = self.loop.begin(self._trial, run_seed=self._seed)
        self._trial += 1
        self.agents = list(self.possible_agents)
        self._touched = [False] * self.config.num_players
        self._shaping_state = self._distances()
        infos = {
            agent: {"outcome": Outcome.IN_GAME.name, "is_success": False, "trial_seed": self.current_seed}
            for agent in self.agents
        }
        return self._wrap(observations), infos

    def step(self, actions: dict):
        if not self.agents:
            raise RuntimeError("the trial is over: call reset()")
        if self.action_set in ("high", "mid"):
            commands = self._from_high(actions)
        else:
            decode = _from_box if self.action_set == "low_box" else _from_tuple
            commands = [
                (NUM_ACTION_TYPES - 1, 0.0, 0.0)
                if actions.get(agent) is None
                else actions[agent]
                if isinstance(actions[agent], _AS_THEY_ARE)
                else decode(actions[agent])
                for agent in self.possible_agents
            ]
        result = self.loop.step(commands)  # an InvalidAction command plays NOOP and counts as invalid
        refused = [str(command) if isinstance(command, InvalidAction) else None for command in commands]
        status = result.status
        rewards = self._rewards(status)
        done = status != Outcome.IN_GAME
        truncated = status == Outcome.OUT_OF_TIME
        terminations = {agent: done and not truncated for agent in self.agents}
        truncations = {agent: truncated for agent in self.agents}
        offense = self.config.offense
        infos = {
            agent: {
                "outcome": status.name,
                "is_success": done and (status == Outcome.GOAL) == (index < offense),
                "cycle": self.game.cycle,
                "invalid_action": refused[index] or self.game.last_invalid[index],
            }
            for index, agent in enumerate(self.possible_agents)
        }
        observations = self._wrap(result.observations)
        if done:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        world, params = self.game.world, self.game.params
        scale = np.array(STATE_SCALE)
        ball = np.concatenate([world.position[0] / scale, world.velocity[0] / params.ball_speed_max])
        angle = np.radians(world.body_angle)
        players = np.column_stack(
            [
                world.position[1:] / scale,
                world.velocity[1:] / params.player_speed_max,
                np.cos(angle),
                np.sin(angle),
                world.stamina / params.stamina_max,
            ]
        )
        return np.clip(np.concatenate([ball, players.ravel()]), -1.0, 1.0).astype(np.float32)

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from sim.render import render_pitch  # imported only when drawing

        return render_pitch(self.game.world, self.config.offense)

    def close(self):
        pass

    # -- helpers ---------------------------------------------------------------------------------------
    def _from_high(self, actions: dict) -> list:
        """Each agent's ``Discrete`` index (or a ``HighLevelAction`` of its set), or with
        ``action_set="mid"`` its mid-level ``(type, (x, y, speed))``, as the action the game's
        controller for its seat plays this cycle (``HFOGame.play_high_level``: from the seat's
        low-level features, and for a defender what it believes of the other players)."""
        commands = []
        for agent in self.possible_agents:
            action = actions.get(agent)
            if action is None:
                commands.append((NUM_ACTION_TYPES - 1, 0.0, 0.0))
                continue
            if isinstance(action, _AS_THEY_ARE):
                commands.append(action)
                continue
            choices = self.high_level_actions[agent]
            if self.action_set == "mid":
                commands.append(_from_mid(action))
                continue
            try:
                number = int(np.asarray(action).item())
                if number != np.asarray(action).item() or not 0 <= number < len(choices):
                    raise ValueError
            except (TypeError, ValueError, OverflowError):
                commands.append(InvalidAction(f"a high action is an index 0..{len(choices) - 1}, got {action!r}"))
                continue
            commands.append(choices[number])
        return commands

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


def _action_space(action_set: str, high_level_size: int) -> spaces.Space:
    if action_set == "high":
        return spaces.Discrete(high_level_size)
    if action_set == "mid":
        return spaces.Tuple(
            (
                spaces.Discrete(len(MidLevelType)),
                spaces.Box(np.array([-1.0, -1.0, 0.0], np.float32), np.array([1.0, 1.0, 3.0], np.float32)),
            )
        )
    if action_set == "low_box":
        return spaces.Box(-1.0, 1.0, (NUM_ACTION_TYPES + 2,), dtype=np.float32)
    return spaces.Tuple(
        (
            spaces.Discrete(NUM_ACTION_TYPES),
            spaces.Box(np.array([-100.0, -180.0], np.float32), np.array([100.0, 180.0], np.float32), dtype=np.float32),
        )
    )


#: actions every action set plays as they are: a low-level command, or a high- or mid-level action
#: (the game's controller plays it); the other seats' policies in ``sim.hfo_gym`` return them
_AS_THEY_ARE = (Action, HighLevelAction, MidLevelAction)


def _from_tuple(action):
    """``(type, (power, direction))`` or anything ``sim.actions.sanitize`` reads."""
    if isinstance(action, tuple) and len(action) == 2:
        kind, parameters = action
        parameters = np.asarray(parameters, dtype=np.float64).ravel()
        return (kind, *(parameters.tolist() + [0.0, 0.0])[:2])
    return action


def _from_mid(action):
    """A ``mid`` action, ``(type, (x, y, speed))`` with type 0..3, as a ``MidLevelAction`` (a
    ``MidLevelAction`` as it is), or an ``InvalidAction`` saying why not."""
    if isinstance(action, MidLevelAction):
        return action
    message = f"a mid action is (type 0..{len(MidLevelType) - 1}, (x, y, speed)), got {action!r}"
    try:
        kind, parameters = action
        number = int(np.asarray(kind).item())
        values = np.asarray(parameters, dtype=np.float64).ravel()
        if number != np.asarray(kind).item() or not 0 <= number < len(MidLevelType) or values.shape != (3,):
            raise ValueError
    except (TypeError, ValueError, OverflowError):
        return InvalidAction(message)
    if not np.isfinite(values).all():
        return InvalidAction(f"a mid action's parameters must be finite, got {values.tolist()}")
    return MidLevelAction(int(MidLevelType.KICK_TO) + number, *values.tolist())


def _from_box(action):
    """The ``low_box`` vector: the best-scored type, ``100 a[6]`` power, ``180 a[7]`` degrees."""
    size = NUM_ACTION_TYPES + 2
    try:
        values = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError):
        return InvalidAction(f"a low_box action is {size} numbers, got {action!r}")
    if values.shape != (size,):
        return InvalidAction(f"a low_box action is {size} numbers, got shape {values.shape}")
    if not np.isfinite(values).all():
        return InvalidAction(f"a low_box action is {size} finite numbers, got {values.tolist()}")
    return (int(np.argmax(values[:NUM_ACTION_TYPES])), 100.0 * values[-2], 180.0 * values[-1])


def parallel_env(**kwargs) -> HFOParallelEnv:
    """The native parallel env (the arguments of ``HFOParallelEnv``)."""
    return HFOParallelEnv(**kwargs)


def raw_env(**kwargs) -> parallel_to_aec_wrapper:
    """The AEC env without PettingZoo's order checks."""
    return parallel_to_aec_wrapper(parallel_env(**kwargs))


def env(**kwargs) -> OrderEnforcingWrapper:
    """The AEC env, as PettingZoo's ``parallel_to_aec`` makes it."""
    return OrderEnforcingWrapper(raw_env(**kwargs))
