"""Half Field Offense: trial placement, the referee and its four outcomes, and ``run_trials``.

An ``HFOGame`` runs one trial at a time on a ``World``: ``reset(seed)`` places the ball and the
players as HFO's referee does, ``step(actions)`` runs one cycle and judges it. Outcomes are checked
every cycle in HFO's order: GOAL, OUT_OF_BOUNDS, CAPTURED_BY_DEFENSE, OUT_OF_TIME. ``run_trials``
plays exactly N trials (HFO plays N + 1) with local policies in every seat.

How a trial is seeded and played (trial ``i`` from ``trial_seed(seed, i)``, seat ``k`` reset with
that seed ``+ k``, a raising policy playing NOOP) is written once, in ``sim.trial.TrialLoop``, which
every path uses: ``run_trials`` here, match logs, the match server, batched rollouts, the envs.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from enum import IntEnum

import numpy as np

from sim.actions import NOOP, sanitize
from sim.config import ConfigError, from_mapping, load_toml
from sim.features import high_level_size, low_level_size
from sim.geometry import PITCH
from sim.params import ServerParams
from sim.perception import Perception
from sim.policy import Policy, SeatSpec
from sim.trial import Observer, Trajectory, TrialLoop, trial_seed
from sim.world import World


class Outcome(IntEnum):
    """Trial status, with HFO's names (``IN_GAME`` while a trial runs)."""

    IN_GAME = 0
    GOAL = 1
    CAPTURED_BY_DEFENSE = 2
    OUT_OF_BOUNDS = 3
    OUT_OF_TIME = 4


OUTCOMES = (Outcome.GOAL, Outcome.CAPTURED_BY_DEFENSE, Outcome.OUT_OF_BOUNDS, Outcome.OUT_OF_TIME)
FEATURE_SETS = ("low", "high")


@dataclass(frozen=True)
class HFOConfig:
    """HFO's options (``hfo --help``), with its defaults."""

    offense: int = 1  #: offense players (HFO's --offense-agents + --offense-npcs)
    defense: int = 1  #: defense players; the first is the goalie
    trials: int = 1000  #: trials to play (exactly this many)
    frames_per_trial: int = 1000  #: a trial longer than this ends OUT_OF_TIME
    untouched_time: int = 100  #: cycles with nobody within kickable distance before OUT_OF_TIME
    #: 0: nobody is placed on the ball; k: offense player k starts at the ball; -1: a random one
    offense_on_ball: int = 0
    ball_x_min: float = 0.0  #: ball x range, as fractions of half a pitch length
    ball_x_max: float = 0.2
    ball_y_min: float = -0.8  #: ball y range, as fractions of half a pitch width
    ball_y_max: float = 0.8
    seed: int = 0
    fullstate: bool = False  #: perfect perception: no view cone, no quantisation
    deterministic: bool = False  #: no action noise (perception quantisation still applies)
    features: str = "low"  #: "low" (58 + 9T + 9O + 1) or "high" (10 + 6T + 3O + 2)

    def __post_init__(self):
        problems = []
        if not 1 <= self.offense <= 11:
            problems.append(f"offense must be 1..11, got {self.offense}")
        if not 0 <= self.defense <= 11:
            problems.append(f"defense must be 0..11, got {self.defense}")
        if self.trials < 0:
            problems.append(f"trials must be >= 0, got {self.trials}")
        if self.frames_per_trial < 1 or self.untouched_time < 1:
            problems.append("frames_per_trial and untouched_time must be >= 1")
        if not -1 <= self.offense_on_ball <= self.offense:
            problems.append(f"offense_on_ball must be -1..{self.offense}, got {self.offense_on_ball}")
        if not (0.0 <= self.ball_x_min <= self.ball_x_max <= 1.0):
            problems.append("need 0 <= ball_x_min <= ball_x_max <= 1")
        if not (-1.0 <= self.ball_y_min <= self.ball_y_max <= 1.0):
            problems.append("need -1 <= ball_y_min <= ball_y_max <= 1")
        if self.features not in FEATURE_SETS:
            problems.append(f"features must be one of {FEATURE_SETS}, got {self.features!r}")
        if problems:
            raise ConfigError("HFO config: " + "; ".join(problems))

    @property
    def num_players(self) -> int:
        return self.offense + self.defense

    def observation_size(self, team: str) -> int:
        mates = (self.offense if team == "offense" else self.defense) - 1
        others = self.defense if team == "offense" else self.offense
        size = low_level_size if self.features == "low" else high_level_size
        return size(mates, others)

    def seat_specs(self) -> list[SeatSpec]:
        specs = []
        for index in range(self.num_players):
            team = "offense" if index < self.offense else "defense"
            unum = index + 1 if team == "offense" else index - self.offense + 1
            mates = (self.offense if team == "offense" else self.defense) - 1
            others = self.defense if team == "offense" else self.offense
            specs.append(
                SeatSpec(
                    team=team,
                    unum=unum,
                    goalie=team == "defense" and unum == 1,
                    teammates=mates,
                    opponents=others,
                    features=self.features,
                    observation_size=self.observation_size(team),
                )
            )
        return specs

    def replace(self, **changes) -> HFOConfig:
        values = asdict(self)
        values.update(changes)
        return HFOConfig(**values)

    @classmethod
    def from_mapping(cls, values: dict, where: str = "[hfo]") -> HFOConfig:
        return from_mapping(cls, values, where)

    @classmethod
    def from_toml(cls, path) -> HFOConfig:
        """The ``[hfo]`` table of a TOML file (defaults where it has none)."""
        return cls.from_mapping(load_toml(path).get("hfo", {}), f"{path} [hfo]")


@dataclass
class TrialRecord:
    """What a trial ended with. ``last_touch`` and ``scorer`` are (team, unum) or None."""

    trial: int
    seed: int
    outcome: Outcome
    cycles: int
    last_touch: tuple[str, int] | None = None
    scorer: tuple[str, int] | None = None
    invalid_actions: int = 0
    trajectory: dict | None = field(default=None, repr=False)

    def summary(self) -> dict:
        return {
            "trial": self.trial,
            "seed": self.seed,
            "outcome": self.outcome.name,
            "cycles": self.cycles,
            "last_touch": list(self.last_touch) if self.last_touch else None,
            "scorer": list(self.scorer) if self.scorer else None,
            "invalid_actions": self.invalid_actions,
        }


@dataclass
class StepResult:
    observations: list[np.ndarray]
    status: Outcome
    events: list[str]


class HFOGame:
    """One HFO field: place a trial, run cycles, judge them."""

    def __init__(self, config: HFOConfig, params: ServerParams | None = None):
        self.config = config
        self.params = params or ServerParams()
        self.specs = config.seat_specs()
        goalies = tuple(spec.goalie for spec in self.specs)
        self.world = World(self.params, config.num_players, goalies)
        self.perception = Perception(self.params, config.offense, config.defense, fullstate=config.fullstate)
        self.rng = np.random.default_rng(0)
        self.cycle = 0
        self.status = Outcome.IN_GAME
        self.last_touch: int | None = None
        self.untouched = 0
        self.defense_holding = 0
        self.invalid_actions = [0] * config.num_players
        self.last_invalid: list[str | None] = [None] * config.num_players
        self.last_commands = np.zeros((config.num_players, 3))  #: what each seat executed last cycle

    # -- trial placement --------------------------------------------------------------------------
    def reset(self, seed: int) -> list[np.ndarray]:
        """Place a new trial from ``seed`` and return every seat's first observation."""
        c, p, g = self.config, self.params, PITCH
        self.rng = np.random.default_rng(seed)
        rng = self.rng
        half_length, half_width, y_limit = g.half_length, g.half_width, g.placement_half_width
        ball = np.array(
            [
                rng.uniform(c.ball_x_min, c.ball_x_max) * half_length,
                rng.uniform(c.ball_y_min, c.ball_y_max) * half_width,
            ]
        )
        players = np.zeros((c.num_players, 2))
        on_ball = c.offense_on_ball if c.offense_on_ball >= 0 else int(rng.integers(1, c.offense + 1))
        for k in range(c.offense):
            radius, angle = g.offense_radius * math.sqrt(rng.uniform()), rng.uniform(-math.pi, math.pi)
            spot = ball + radius * np.array([math.cos(angle), math.sin(angle)])
            if k + 1 == on_ball:
                spot = ball - np.array([p.player_size + p.ball_size + 0.2, 0.0])
            players[k] = np.clip(spot[0], g.offense_x_min, half_length), np.clip(spot[1], -y_limit, y_limit)
        for k in range(c.defense):
            index = c.offense + k
            if k == 0:
                players[index] = (half_length, 0.0)
            else:
                players[index] = rng.uniform(g.defense_x_min, half_length), rng.uniform(-y_limit, y_limit)
        # everybody starts facing the ball, as agent2d's players turn to it at a reset
        delta = ball - players
        angles = np.degrees(np.arctan2(delta[:, 1], delta[:, 0]))
        self.world.set_state(ball, (0.0, 0.0), players, angles)
        self.cycle = 0
        self.status = Outcome.IN_GAME
        self.last_touch = None
        self.untouched = 0
        self.defense_holding = 0
        self.invalid_actions = [0] * c.num_players
        self.last_invalid = [None] * c.num_players
        self.perception.reset()
        self.perception.update(self.world)
        self._note_touches()
        return self.observations()

    def observations(self) -> list[np.ndarray]:
        if self.config.features == "high":
            return self.perception.high_level(self.world)
        return self.perception.low_level(self.world)

    # -- one cycle -------------------------------------------------------------------------------
    def step(self, actions: Sequence) -> StepResult:
        """Run one cycle with one action per seat (anything; unreadable actions become NOOP and
        are counted) and judge it. Stepping a finished trial raises."""
        if self.status != Outcome.IN_GAME:
            raise RuntimeError("the trial is over: call reset() first")
        if len(actions) != self.config.num_players:
            raise ValueError(f"need {self.config.num_players} actions, got {len(actions)}")
        commands = np.empty((self.config.num_players, 3))
        for index, action in enumerate(actions):
            clean, reason = sanitize(action)
            self.last_invalid[index] = reason
            if reason is not None:
                self.invalid_actions[index] += 1
            commands[index] = clean
        return self.step_commands(commands)

    def step_commands(self, commands: np.ndarray) -> StepResult:
        """``step`` for an already sanitized (n, 3) command array."""
        self.last_commands = commands
        world = self.world
        previous_ball = world.position[0].copy()
        world.step(commands, None if self.config.deterministic else self.rng)
        self.cycle += 1
        events = self._judge(previous_ball)
        self.perception.update(world)
        return StepResult(self.observations(), self.status, events)

    def _note_touches(self) -> np.ndarray:
        kickable = self.world.kickable()
        for index in self.world.kicked_by:
            self.last_touch = index
        if kickable.any():
            self.untouched = 0
        else:
            self.untouched += 1
        return kickable

    def _judge(self, previous_ball: np.ndarray) -> list[str]:
        c, p, world = self.config, self.params, self.world
        kickable = self._note_touches()
        x, y = world.position[0]
        half_length, half_goal = p.pitch_length / 2, p.goal_width / 2
        events = []
        status = Outcome.IN_GAME
        if x > half_length + p.ball_size:
            # where the ball crossed the goal line (it may have moved up to 3 m this cycle)
            x0, y0 = previous_ball
            crossing_y = y0 + (y - y0) * (half_length - x0) / (x - x0) if x != x0 else y
            status = Outcome.GOAL if abs(crossing_y) <= half_goal else Outcome.OUT_OF_BOUNDS
        elif x < 0.0 or abs(y) > p.pitch_width / 2:
            status = Outcome.OUT_OF_BOUNDS
        if status == Outcome.IN_GAME and c.defense > 0:
            defense = kickable[c.offense :]
            goalie_has_it = bool(defense[0]) or world.caught_by == c.offense
            if defense.any():
                self.defense_holding += 1
            else:
                self.defense_holding = 0
            if goalie_has_it or self.defense_holding >= 2:
                status = Outcome.CAPTURED_BY_DEFENSE
        if status == Outcome.IN_GAME and (self.untouched >= c.untouched_time or self.cycle >= c.frames_per_trial):
            status = Outcome.OUT_OF_TIME
        if world.caught_by >= 0:
            events.append(f"catch by defense {world.caught_by - c.offense + 1}")
        if status != Outcome.IN_GAME:
            events.append(status.name)
        self.status = status
        return events

    # -- who did it ------------------------------------------------------------------------------
    def seat_name(self, index: int | None) -> tuple[str, int] | None:
        if index is None:
            return None
        spec = self.specs[index]
        return spec.team, spec.unum

    def record(self, trial: int, seed: int) -> TrialRecord:
        scorer = None
        if self.status == Outcome.GOAL and self.last_touch is not None and self.last_touch < self.config.offense:
            scorer = self.seat_name(self.last_touch)
        return TrialRecord(
            trial=trial,
            seed=seed,
            outcome=self.status,
            cycles=self.cycle,
            last_touch=self.seat_name(self.last_touch),
            scorer=scorer,
            invalid_actions=sum(self.invalid_actions),
        )

    def snapshot(self) -> dict:
        """The physical state now, for trajectories and match logs."""
        world = self.world
        return {
            "ball": world.position[0].copy(),
            "ball_velocity": world.velocity[0].copy(),
            "players": world.position[1:].copy(),
            "player_velocities": world.velocity[1:].copy(),
            "body_angles": world.body_angle.copy(),
            "stamina": world.stamina.copy(),
        }


# -- trials with local policies -------------------------------------------------------------------
def run_trials(
    config: HFOConfig,
    policies: Sequence[Policy],
    *,
    params: ServerParams | None = None,
    trials: int | None = None,
    first_trial: int = 0,
    record_trajectories: bool = False,
    on_trial: Callable[[TrialRecord], None] | None = None,
    observers: Sequence[Observer] = (),
) -> list[TrialRecord]:
    """Play trials ``first_trial .. first_trial + trials - 1`` of ``config`` with one local policy per
    seat (offense first, then defense; the first defender is the goalie), under the trial rule of
    ``sim.trial``. ``record_trajectories`` keeps every frame in ``record.trajectory``; ``observers``
    (``sim.trial.Observer``) see every trial too (``sim.trial.CycleRecords(league.live.LiveStream(...))``
    draws the run live)."""
    loop = TrialLoop(HFOGame(config, params), [*([Trajectory()] if record_trajectories else []), *observers])
    loop.check_policies(policies)
    count = config.trials if trials is None else trials
    records = []
    for trial in range(first_trial, first_trial + count):
        record = loop.play(trial, policies)
        records.append(record)
        if on_trial is not None:
            on_trial(record)
    return records


__all__ = [
    "HFOConfig",
    "HFOGame",
    "NOOP",
    "Outcome",
    "OUTCOMES",
    "StepResult",
    "TrialRecord",
    "run_trials",
    "trial_seed",
]
