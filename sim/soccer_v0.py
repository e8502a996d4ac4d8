"""Full matches in PettingZoo: ``soccer_v0.env()`` (AEC), ``soccer_v0.parallel_env()`` (``ParallelEnv``),
``soccer_v0.raw_env()``.

A thin view over ``sim.match_game.MatchGame`` (``sim.match.Match``'s engine and rcssserver's referees,
every player's perception). One call to ``step`` is one server cycle (100 ms of the clock when the
ball is in play; the stopped cycles of a set play, a goal or before a kick-off count too); an
episode is one match, to time over. The parallel env is the native one; ``env()`` is it converted by
PettingZoo's ``parallel_to_aec`` (``raw_env()`` without the ``OrderEnforcingWrapper``), so every agent
acts in turn and the cycle runs when the last one has.

## Agents
``left_1 .. left_m`` then ``right_1 .. right_n``, by uniform number; ``left_1`` and ``right_1`` are
the goalies. With ``opponent`` (an object with ``sim.match_game.Team``'s ``reset(side, players,
seed)`` and ``act(views) -> commands``, such as ``teachers.teams.FormationTeam``), the side named by
``opponent_side`` ("right" by default) is played by it and only the other side's players are
agents; ``teachers.envs.soccer_env(opponent="formation")`` takes a team by name.

## Observation space
``Box(-1, 1, (21 + 3m + 3n,), float32)`` for every agent of an m v n match (one size for both
sides), built from the agent's own ``PlayerView`` only (what it believes, with the view cone, noise
and memory of ``sim.perception``; ``fullstate=True`` removes them), in its team's frame: its own goal
at x = -52.5 whichever side it plays on. docs/ENVS.md, "soccer_v0", lists every index: the player
itself (position, velocity, body angle, stamina), the ball it believes (relative position and
velocity, a validity flag, kickable), the play mode as a one-hot of four, the time left, the score
difference, goalie and holding flags, then one slot (valid flag, relative position) per team index
of its own team (its own slot stays zero) and of the other team.

## Action space
HFO's low-level set, as ``sim.hfo_v0`` has it, so policies port: ``action_set="low"`` (default)
``Tuple(Discrete(6), Box([-100, -180], [100, 180]))`` (0 DASH, 1 TURN, 2 TACKLE, 3 KICK, 4 CATCH, 5
NOOP; ``(power, direction)``), or ``action_set="low_box"`` one ``Box(-1, 1, (8,), float32)`` (the
highest of ``a[0:6]`` is the type, ``power = 100 a[6]``, ``direction = 180 a[7]``). A
``sim.actions.Action`` is played as it is, and a ``sim.match_game.Move(x, y)`` is rcssserver's
``move`` (team frame; legal before a kick-off, after a goal, and for the goalie holding the ball in
its free kick). Unreadable actions play NOOP and ``infos[agent]["invalid_action"]`` says why.

## Kick-off placement
The space has no MOVE. With ``auto_place=True`` (default), in every cycle of ``before_kick_off`` and
after a goal, the env moves each agent whose action is not a ``Move`` to its kick-off place
(``sim.match_game.KICK_OFF``, a 4-4-2, row k for team index k, or ``kick_off_places``; the side not kicking off keeps
out of the centre circle: x at most -10 m), then plays its action (only turns take effect before a
kick-off). ``auto_place=False`` leaves the placement to the agents' ``Move``s.

## Rewards
Sparse: +1 to every agent of the team that scores, -1 to every agent of the team conceding, in the
cycle the goal is given; 0 otherwise.

## Episode end
Every agent terminates at time over (``time_over``: the normal halves, and extra halves when the
rules play them). ``max_cycles`` (None: no limit) truncates every agent after that many cycles.
``infos[agent]``: ``play_mode`` (rcssserver's name), ``score`` (ours, theirs), ``time`` (the match
clock), ``cycle`` (cycles played), ``match_seed``, ``invalid_action``, ``outcome`` (``IN_GAME``, then
``WON``, ``DRAWN`` or ``LOST``) and ``is_success`` (True at the end of a match the agent's team won).

## State
``state()``: the true global state, ``state_space = Box(-1, 1, (4 + 7n + 5,), float32)`` for n
players: the ball's position and velocity, per player (seat order: left then right) position,
velocity, cosine and sine of the body angle and stamina (scaled as ``sim.hfo_v0``'s: 60 m, 40 m, the
maximum speeds and stamina), then the time left, the score difference (left minus right, over 5), and
flags for play on, a left set play and a right set play; clipped to [-1, 1].

## Seeding
``reset(seed=s)`` plays match 0 of seed ``s``, each later ``reset()`` the next; match ``i`` is the
match ``sim.match_game.play_match(..., seed=infos[agent]["match_seed"])`` plays with the same
commands (``sim.trial.trial_seed(s, i)``; the opponent is reset with ``side``, its player count and
that seed, + 1 when it plays the right side, as ``play_match`` resets its teams).

## Copies
The env pickles and deep-copies (the pymunk space is rebuilt in the copy), mid-match too, and a copy
plays on exactly as the original would (the opponent is copied with it).

## Arguments
``left``, ``right`` (players per team, 1..11), ``rules`` (``sim.match.MatchRules``), ``half_time``
(cycles; replaces the rules' ``half_time``), ``opponent``, ``opponent_side``, ``action_set``,
``fullstate``, ``deterministic`` (no noise in the world), ``max_cycles``, ``auto_place``,
``kick_off_places``, ``render_mode`` (None or "rgb_array": the whole pitch, left team in the offense
colour), ``params`` (``ServerParams``).

## Version history
- v0: first release.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec_wrapper
from pettingzoo.utils.wrappers import OrderEnforcingWrapper

from sim.actions import NOOP, Action
from sim.config import ConfigError
from sim.hfo_v0 import STATE_SCALE, _action_space, _from_box, _from_tuple
from sim.match import LEFT, RIGHT, TAKER, MatchRules, PlayMode
from sim.match_game import KICK_OFF, MatchGame, Move, PlayerView
from sim.params import ServerParams
from sim.trial import trial_seed

ACTION_SETS = ("low", "low_box")
SIDES = {"left": LEFT, "right": RIGHT}

NOT_KICKING_X = -10.0

#: observation layout: the fixed part's indices (docs/ENVS.md lists them), then the slots
SELF_X, SELF_Y, SELF_VX, SELF_VY, BODY_SIN, BODY_COS, STAMINA = range(7)
BALL_VALID, BALL_X, BALL_Y, BALL_VX, BALL_VY, KICKABLE = range(7, 13)
MODE_STOPPED, MODE_OURS, MODE_THEIRS, MODE_PLAY_ON = range(13, 17)
TIME_LEFT, SCORE_DIFF, IS_GOALIE, HOLDING = range(17, 21)
FIXED = 21
SLOT = 3  #: valid, relative x, relative y
#: scales: the half pitch for the player's own position, the pitch for relative positions, goals
HALF = (52.5, 34.0)
PITCH_SIZE = (105.0, 68.0)
SCORE_SCALE = 5.0
_PITCH = np.array(PITCH_SIZE)

_STOPPED_FOR_PLACEMENT = (PlayMode.BEFORE_KICK_OFF, PlayMode.AFTER_GOAL_L, PlayMode.AFTER_GOAL_R)


def observation_size(team: int, others: int) -> int:
    """The length of the observation of a player of a ``team``-player side against ``others``."""
    return FIXED + SLOT * (team + others)


def observe(view: PlayerView, team: int, others: int, normal_time: int, params: ServerParams) -> np.ndarray:
    """The observation vector of one player's view (docs/ENVS.md, "soccer_v0")."""
    return observe_team([view], team, others, normal_time, params)[0]


def observe_team(views: list[PlayerView], team: int, others: int, normal_time: int, params: ServerParams) -> np.ndarray:
    """The observation vectors of a team's views, one row each (``observe`` of each)."""
    count = len(views)
    out = np.zeros((count, observation_size(team, others)), dtype=np.float64)
    me = np.array([view.position for view in views], dtype=np.float64).reshape(count, 2)
    out[:, SELF_X : SELF_Y + 1] = me / HALF
    out[:, SELF_VX : SELF_VY + 1] = np.array([view.velocity for view in views]) / params.player_speed_max
    angle = np.radians([view.body for view in views])
    out[:, BODY_SIN], out[:, BODY_COS] = np.sin(angle), np.cos(angle)
    rest = [
        (
            view.stamina,
            view.ball is not None,
            view.kickable,
            view.mode == PlayMode.PLAY_ON,
            view.ours is True,
            view.ours is False,
            view.time,
            view.score[0] - view.score[1],
            view.goalie,
            view.holding,
        )
        for view in views
    ]
    stamina, seen, kickable, play_on, ours, theirs, time, lead, goalie, holding = np.array(rest, dtype=np.float64).T
    out[:, STAMINA] = stamina / params.stamina_max
    out[:, BALL_VALID] = seen
    out[:, KICKABLE] = kickable
    out[:, MODE_PLAY_ON] = play_on
    out[:, MODE_OURS] = ours * (1.0 - play_on)
    out[:, MODE_THEIRS] = theirs * (1.0 - play_on)
    out[:, MODE_STOPPED] = 1.0 - out[:, MODE_OURS : MODE_PLAY_ON + 1].sum(axis=1)
    out[:, TIME_LEFT] = np.maximum(normal_time - time, 0.0) / normal_time
    out[:, SCORE_DIFF] = lead / SCORE_SCALE
    out[:, IS_GOALIE] = goalie
    out[:, HOLDING] = holding
    seen_rows = [row for row, view in enumerate(views) if view.ball is not None]
    if seen_rows:
        ball = np.array([views[row].ball for row in seen_rows], dtype=np.float64)
        out[seen_rows, BALL_X : BALL_Y + 1] = (ball - me[seen_rows]) / _PITCH
        moving = [row for row in seen_rows if views[row].ball_velocity is not None]
        if moving:
            velocity = np.array([views[row].ball_velocity for row in moving], dtype=np.float64)
            out[moving, BALL_VX : BALL_VY + 1] = velocity / params.ball_speed_max
    # the slots: every believed player of every view at once
    ids = [view.teammate_ids for view in views] + [view.opponent_ids + team for view in views]
    counts = [len(index) for index in ids]
    if sum(counts):
        believed = np.concatenate([view.teammates for view in views] + [view.opponents for view in views])
        rows = np.repeat(np.tile(np.arange(count), 2), counts)
        columns = FIXED + SLOT * np.concatenate(ids)
        relative = (believed.reshape(-1, 2) - me[rows]) / _PITCH
        out[rows, columns] = 1.0
        out[rows, columns + 1] = relative[:, 0]
        out[rows, columns + 2] = relative[:, 1]
    return np.clip(out, -1.0, 1.0).astype(np.float32)


class SoccerParallelEnv(ParallelEnv):
    metadata = {"name": "soccer_v0", "render_modes": ["rgb_array"], "render_fps": 10, "is_parallelizable": True}

    def __init__(
        self,
        left: int = 11,
        right: int = 11,
        *,
        rules: MatchRules | None = None,
        half_time: int | None = None,
        opponent=None,
        opponent_side: str = "right",
        action_set: str = "low",
        fullstate: bool = False,
        deterministic: bool = False,
        max_cycles: int | None = None,
        auto_place: bool = True,
        kick_off_places=None,
        render_mode: str | None = None,
        params: ServerParams | None = None,
    ):
        if not (1 <= left <= 11 and 1 <= right <= 11):
            raise ConfigError(f"a team has 1 to 11 players, got {left} v {right}")
        if action_set not in ACTION_SETS:
            raise ValueError(f"action_set must be one of {ACTION_SETS}, got {action_set!r}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        if opponent_side not in SIDES:
            raise ValueError(f"opponent_side must be 'left' or 'right', got {opponent_side!r}")
        if isinstance(opponent, str):
            raise TypeError(
                f"opponent must be a team object (reset, act), got the name {opponent!r}: "
                "teachers.envs.soccer_env(opponent=...) takes a team by name"
            )
        if opponent is not None and not (callable(getattr(opponent, "act", None)) and hasattr(opponent, "reset")):
            raise TypeError(f"opponent must have reset(side, players, seed) and act(views), got {opponent!r}")
        if max_cycles is not None and max_cycles < 1:
            raise ValueError(f"max_cycles must be at least 1 or None, got {max_cycles}")
        rules = rules or MatchRules()
        if half_time is not None:
            rules = dataclasses.replace(rules, half_time=half_time)
        self.rules = rules
        self.params = params or ServerParams()
        self.counts = (left, right)
        self.opponent = opponent
        self.opponent_side = SIDES[opponent_side] if opponent is not None else None
        self.action_set = action_set
        self.fullstate = fullstate
        self.deterministic = deterministic
        self.max_cycles = max_cycles
        self.auto_place = auto_place
        places = KICK_OFF if kick_off_places is None else np.asarray(kick_off_places, dtype=np.float64)
        if places.ndim != 2 or places.shape[1] != 2 or len(places) < max(left, right) or not np.isfinite(places).all():
            raise ValueError(f"kick_off_places must be {max(left, right)} or more finite (x, y) rows, got {places!r}")
        self.kick_off_places = places
        self.render_mode = render_mode
        #: (side, team index, seat) of each possible agent
        self._seats: dict[str, tuple[int, int, int]] = {}
        for side, name, first, count in ((LEFT, "left", 0, left), (RIGHT, "right", left, right)):
            if side == self.opponent_side:
                continue
            for k in range(count):
                self._seats[f"{name}_{k + 1}"] = (side, k, first + k)
        self.possible_agents = list(self._seats)
        self.agents: list[str] = []
        self.observation_spaces = {
            agent: spaces.Box(-1.0, 1.0, (observation_size(*self._sizes(side)),), dtype=np.float32)
            for agent, (side, _, _) in self._seats.items()
        }
        self.action_spaces = {agent: _action_space(action_set, 0) for agent in self.possible_agents}
        self.state_space = spaces.Box(-1.0, 1.0, (4 + 7 * (left + right) + 5,), dtype=np.float32)
        self.game: MatchGame | None = None
        self._seed: int | None = None  # drawn at the first reset without a seed
        self._match = 0

    def _sizes(self, side: int) -> tuple[int, int]:
        left, right = self.counts
        return (left, right) if side == LEFT else (right, left)

    def observation_space(self, agent: str) -> spaces.Box:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        return self.action_spaces[agent]

    def reset(self, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            self._seed, self._match = int(seed), 0
        elif self._seed is None:
            self._seed = int(np.random.SeedSequence().entropy % (2**31))
        self.match_seed = trial_seed(self._seed, self._match)
        self._match += 1
        self.game = MatchGame(
            *self.counts,
            self.rules,
            self.params,
            seed=self.match_seed,
            deterministic=self.deterministic,
            fullstate=self.fullstate,
        )
        if self.opponent is not None:
            side = self.opponent_side
            self.opponent.reset(side, self.counts[0 if side == LEFT else 1], self.match_seed + (side == RIGHT))
        self.cycle = 0
        self.agents = list(self.possible_agents)
        self._views = {side: self.game.views(side) for side in (LEFT, RIGHT)}
        infos = {agent: self._info(agent, None, False) for agent in self.agents}
        return self._observe(), infos

    def step(self, actions: dict):
        if not self.agents:
            raise RuntimeError("the match is over: call reset()")
        game, match = self.game, self.game.match
        commands = {LEFT: [NOOP] * self.counts[0], RIGHT: [NOOP] * self.counts[1]}
        if self.opponent is not None:
            side = self.opponent_side
            try:
                commands[side] = list(self.opponent.act(self._views[side]))
            except Exception as error:  # a broken team plays NOOP for the cycle, counted as invalid
                commands[side] = [error] * self.counts[0 if side == LEFT else 1]
        placing = self.auto_place and match.mode in _STOPPED_FOR_PLACEMENT
        if placing:
            kicker = {PlayMode.AFTER_GOAL_L: RIGHT, PlayMode.AFTER_GOAL_R: LEFT}.get(match.mode, match.kick_off_side)
        for agent, (side, k, seat) in self._seats.items():
            command = _decode(actions.get(agent), self.action_set)
            if placing and not isinstance(command, Move):
                x, y = self.kick_off_places[k]
                if side != kicker:
                    x = min(x, NOT_KICKING_X)
                match.move(seat, float(x), float(y))
            commands[side][k] = command
        before = tuple(match.score)
        game.step(commands[LEFT], commands[RIGHT])
        self.cycle += 1
        scored = (match.score[0] - before[0], match.score[1] - before[1])
        over = match.over
        truncated = not over and self.max_cycles is not None and self.cycle >= self.max_cycles
        self._views = {side: game.views(side) for side in (LEFT, RIGHT)}
        rewards, infos = {}, {}
        for agent, (side, _, seat) in self._seats.items():
            ours, theirs = scored if side == LEFT else scored[::-1]
            rewards[agent] = float(ours - theirs)
            infos[agent] = self._info(agent, game.last_invalid[seat], over or truncated)
        terminations = {agent: over for agent in self.agents}
        truncations = {agent: truncated for agent in self.agents}
        observations = self._observe()
        if over or truncated:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        if self.game is None:
            raise RuntimeError("call reset() before state()")
        match, world, params = self.game.match, self.game.match.world, self.params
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
        normal = self.rules.normal_time
        taker = TAKER.get(match.mode)
        tail = [
            max(normal - match.time, 0) / normal,
            (match.score[0] - match.score[1]) / SCORE_SCALE,
            float(match.mode == PlayMode.PLAY_ON),
            float(taker == LEFT),
            float(taker == RIGHT),
        ]
        return np.clip(np.concatenate([ball, players.ravel(), tail]), -1.0, 1.0).astype(np.float32)

    def render(self):
        if self.render_mode != "rgb_array" or self.game is None:
            return None
        from sim.render import render_pitch  # imported only when drawing

        return render_pitch(self.game.match.world, self.counts[0], half=False)

    def close(self):
        pass

    # -- helpers ---------------------------------------------------------------------------------------
    def _observe(self) -> dict:
        normal = self.rules.normal_time
        rows = {
            side: observe_team(views, *self._sizes(side), normal, self.params)
            for side, views in self._views.items()
            if side != self.opponent_side
        }
        return {agent: rows[side][k] for agent, (side, k, _) in self._seats.items()}

    def _info(self, agent: str, invalid: str | None, done: bool) -> dict:
        side = self._seats[agent][0]
        match = self.game.match
        ours, theirs = (match.score[0], match.score[1]) if side == LEFT else (match.score[1], match.score[0])
        outcome = "IN_GAME" if not done else "WON" if ours > theirs else "LOST" if ours < theirs else "DRAWN"
        return {
            "play_mode": match.mode.log_name,
            "score": (ours, theirs),
            "time": match.time,
            "cycle": self.cycle,
            "match_seed": self.match_seed,
            "invalid_action": invalid,
            "outcome": outcome,
            "is_success": outcome == "WON",
        }


def _decode(action, action_set: str):
    """An agent's action as a command ``MatchGame.step`` takes: NOOP for None, an ``Action`` or a
    ``Move`` as it is, the space's encodings decoded (an unreadable one as an ``InvalidAction``)."""
    if action is None:
        return NOOP
    if isinstance(action, (Action, Move)):
        return action
    return _from_box(action) if action_set == "low_box" else _from_tuple(action)


def parallel_env(left: int = 11, right: int = 11, **kwargs) -> SoccerParallelEnv:
    """The native parallel env (the arguments of ``SoccerParallelEnv``)."""
    return SoccerParallelEnv(left, right, **kwargs)


def raw_env(left: int = 11, right: int = 11, **kwargs) -> parallel_to_aec_wrapper:
    """The AEC env without PettingZoo's order checks."""
    return parallel_to_aec_wrapper(parallel_env(left, right, **kwargs))


def env(left: int = 11, right: int = 11, **kwargs) -> OrderEnforcingWrapper:
    """The AEC env, as PettingZoo's ``parallel_to_aec`` makes it."""
    return OrderEnforcingWrapper(raw_env(left, right, **kwargs))


__all__ = [
    "KICK_OFF",
    "SoccerParallelEnv",
    "env",
    "observation_size",
    "observe",
    "observe_team",
    "parallel_env",
    "raw_env",
]
