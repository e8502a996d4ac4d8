"""Half Field Offense: trial placement, the referee and its four outcomes, and ``run_trials``.

An ``HFOGame`` runs one trial at a time on a ``World``: ``reset(seed)`` places the ball and the
players as HFO's referee does (``HFORef::resetField``: the offense on shuffled 10.5 m cells around
the ball, the goalie on its goal line, the other defenders in front of the goal), ``step(actions)``
runs one cycle and the ``Referee`` judges it as ``HFORef::analyse`` does, in HFO's order: GOAL (the
ball's path crossed the goal line between the posts), OUT_OF_BOUNDS (the previous cycle's ball was
outside the half), CAPTURED_BY_DEFENSE (two cycles of defense possession, not necessarily
consecutive and reset only by the offense's, or the goalie within reach of the ball), OUT_OF_TIME
(more than ``untouched_time`` cycles untouched, or more than ``frames_per_trial`` cycles). A trial's
``cycles`` is HFO's trial duration: the placement is cycle 0, and the first judged cycle is 1.
``judge_states`` runs the referee on recorded states (the golden traces of the real HFO; the rules,
their sources and their tests are in docs/FIDELITY.md). ``run_trials`` plays exactly N trials (HFO
plays N + 1) with local policies in every seat.

How a trial is seeded and played (trial ``i`` from ``trial_seed(seed, i)``, seat ``k`` reset with
that seed ``+ k``, a raising policy playing NOOP) is written once, in ``sim.trial.TrialLoop``, which
every path uses: ``run_trials`` here, match logs, the match server, batched rollouts, the envs.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from enum import IntEnum

import numpy as np

from sim.actions import NOOP, InvalidAction, sanitize, server_commands
from sim.config import ConfigError, from_mapping, load_toml
from sim.features import high_level_size, low_level_size
from sim.geometry import PITCH
from sim.highlevel import NO_LOOK, Controller, HighLevelAction, MidLevelAction, believed_players, last_ball_position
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
BODY_ANGLES = ("kickoff", "uniform")
CARRIES = ("trial", "run")


@dataclass(frozen=True)
class HFOConfig:
    """HFO's options (``hfo --help``), with its defaults."""

    offense: int = 1  #: offense players (HFO's --offense-agents + --offense-npcs)
    defense: int = 1  #: defense players; the first is the goalie
    trials: int = 1000  #: trials to play (exactly this many)
    frames_per_trial: int = 1000  #: a trial longer than this ends OUT_OF_TIME
    untouched_time: int = 100  #: cycles with nobody within kickable distance before OUT_OF_TIME
    #: 0: nobody is placed on the ball; k: offense player k starts at the ball; -1: a random one
    #: (HFO's --offense-on-ball with a number above the offense's)
    offense_on_ball: int = 0
    ball_x_min: float = 0.0  #: ball x range, as fractions of half a pitch length
    ball_x_max: float = 0.2
    ball_y_min: float = -0.8  #: ball y range, as fractions of half a pitch width
    ball_y_max: float = 0.8
    seed: int = 0
    fullstate: bool = False  #: perfect perception: no view cone, no quantisation
    deterministic: bool = False  #: no action noise (perception quantisation still applies)
    features: str = "low"  #: "low" (58 + 9T + 9O + 1) or "high" (10 + 6T + 3O + 2)
    #: players' body angles at a trial's start: "kickoff" (both teams facing the other's goal, as
    #: HFO's first trial has them) or "uniform" (docs/FIDELITY.md, "Placement")
    body_angles: str = "kickoff"
    #: cycles at a trial's start in which every seat plays NOOP, as HFO's Python API does after its
    #: first trial (``HFOEnvironment::step``); 0 for none
    start_noops: int = 2
    #: what a trial takes from the trials before it in the same game: "trial" (nothing: a trial
    #: depends on its seed alone) or "run" (what HFO's server and agent processes carry from one
    #: trial into the next: from the second trial on, every player's body and neck angles, each
    #: seat's beliefs and view, SHOOT's stale course and DRIBBLE's action-chain graph; a trial then
    #: depends on the trials played before it in the same game; docs/FIDELITY.md, "Placement")
    carry: str = "trial"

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
        if self.body_angles not in BODY_ANGLES:
            problems.append(f"body_angles must be one of {BODY_ANGLES}, got {self.body_angles!r}")
        if not 0 <= self.start_noops <= 10:
            problems.append(f"start_noops must be 0..10, got {self.start_noops}")
        if self.carry not in CARRIES:
            problems.append(f"carry must be one of {CARRIES}, got {self.carry!r}")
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


#: cycles of defense possession that end a trial (``HFORef::TURNOVER_TIME``, rcssserver ``src/referee.cpp``)
TURNOVER_TIME = 2


class Referee:
    """HFO's referee (``HFORef::analyse`` in rcssserver ``src/referee.cpp``, rewritten here): judges
    one trial cycle by cycle on the ball's and the players' positions.

    ``start(ball)`` begins a trial at its placement (HFO's ``resetField``: nothing is judged in the
    trial's first cycle, the placement). ``judge(cycle, ball, players)`` judges the state after
    cycle ``cycle`` (1, 2, ... counted from the placement, so the cycle a trial ends in is HFO's trial
    duration, ``end - start`` of its ``.hfo`` log), in HFO's order:

    1. GOAL: the ball crossed the goal line between the previous cycle and this one
       (``Referee::crossGoalLine``: the line ``ball_size`` behind x = 52.5, the crossing point
       interpolated on the ball's path, inside the posts' outer edges ``goal_width / 2 + goal_post_radius``);
    2. OUT_OF_BOUNDS: the *previous* cycle's ball was outside HFO's half (``HFORef::inHFOArea``:
       ``0 <= x <= 52.5``, ``|y| <= 34``), so the call comes one cycle after the ball left;
    3. CAPTURED_BY_DEFENSE: the take time has reached ``TURNOVER_TIME``;
    4. OUT_OF_TIME: the untouched time is above ``untouched_time`` or the cycle above
       ``frames_per_trial`` (both strict);
    5. else the cycle is counted: the untouched time goes up by one, and the players are scanned
       in seat order (HFO's: offense, then defense from the goalie, by uniform number) for one whose
       centre is closer to the ball than the kickable area (``player_size + ball_size +
       kickable_margin``): anybody within resets the untouched time and becomes the holder; the scan
       stops at the first defender, whose team's take time goes up by one; any offense player within
       (before it in the scan) resets the take time to 0, so a contested ball is the offense's. The
       take time is reset by nothing else: it accumulates over cycles that need not be consecutive.
       If the holder is the goalie (defense seat 1, HFO's unum 1) the trial ends CAPTURED_BY_DEFENSE
       at once, contested or not. A catch ends a trial this way: it moves the goalie next to the
       ball (``Player::goalieCatch``, ``sim.world``), within the kickable area.
    """

    def __init__(self, config: HFOConfig, params: ServerParams):
        self.offense, self.defense = config.offense, config.defense
        self.untouched_time, self.frames_per_trial = config.untouched_time, config.frames_per_trial
        self.kickable_area = params.player_size + params.ball_size + params.kickable_margin
        self._reach_squared = self.kickable_area**2
        self.goal_line = PITCH.half_length + params.ball_size
        self.goal_mouth = PITCH.goal_half_width + params.goal_post_radius
        self.start(np.zeros(2))

    def start(self, ball) -> None:
        """A trial placed with the ball at ``ball``: every count back to zero (``resetField``)."""
        self.previous_ball = (float(ball[0]), float(ball[1]))
        self.take_time = 0
        self.untouched = 0
        self.holder: int | None = None  #: seat of the last player found within the kickable area

    def crossed_goal_line(self, ball) -> bool:
        """``Referee::crossGoalLine`` for the attacked goal, from the previous ball to ``ball``."""
        (x0, y0), (x, y) = self.previous_ball, (float(ball[0]), float(ball[1]))
        if x == x0 or abs(x) <= self.goal_line or abs(x0) > self.goal_line or x <= 0.0:
            return False  # no move along x, not over the line now, over it before, or the other half
        if abs(y0) > self.goal_mouth and abs(x0) > PITCH.half_length:
            return False  # from behind the goal line outside the posts
        crossing_y = y0 + (y - y0) / (x - x0) * (self.goal_line - x0)
        return abs(crossing_y) <= self.goal_mouth

    def in_area(self, ball) -> bool:
        """``HFORef::inHFOArea``: the attacked half, its lines included."""
        x, y = ball
        return 0.0 <= x <= PITCH.half_length and abs(y) <= PITCH.half_width

    def judge(self, cycle: int, ball, players) -> Outcome:
        """The outcome after cycle ``cycle`` with the ball at ``ball`` and the players at ``players``
        ((n, 2), seat order); ``IN_GAME`` while the trial goes on."""
        ball = (float(ball[0]), float(ball[1]))
        status = Outcome.IN_GAME
        if self.crossed_goal_line(ball):
            status = Outcome.GOAL
        elif not self.in_area(self.previous_ball):
            status = Outcome.OUT_OF_BOUNDS
        elif self.take_time >= TURNOVER_TIME:
            status = Outcome.CAPTURED_BY_DEFENSE
        elif self.untouched > self.untouched_time or cycle > self.frames_per_trial:
            status = Outcome.OUT_OF_TIME
        else:
            self.untouched += 1
            offense_has_it = False
            bx, by = ball
            for index, (x, y) in enumerate(players.tolist() if isinstance(players, np.ndarray) else players):
                if (x - bx) ** 2 + (y - by) ** 2 >= self._reach_squared:
                    continue
                self.holder, self.untouched = index, 0
                if index < self.offense:
                    offense_has_it = True
                else:
                    self.take_time += 1
                    break
            if offense_has_it:
                self.take_time = 0
            if self.defense > 0 and self.holder == self.offense:
                status = Outcome.CAPTURED_BY_DEFENSE
        self.previous_ball = ball
        return status


def judge_states(config: HFOConfig, balls, players, params: ServerParams | None = None) -> tuple[Outcome, int]:
    """A trial's states through the referee: ``balls`` (N + 1, 2) and ``players`` (N + 1, n, 2) from
    the placement (row 0) on. Returns the first outcome and its cycle, or ``(IN_GAME, N)``."""
    referee = Referee(config, params or ServerParams())
    referee.start(balls[0])
    for cycle in range(1, len(balls)):
        status = referee.judge(cycle, balls[cycle], players[cycle])
        if status != Outcome.IN_GAME:
            return status, cycle
    return Outcome.IN_GAME, len(balls) - 1


class HFOGame:
    """One HFO field: place a trial, run cycles, judge them."""

    def __init__(self, config: HFOConfig, params: ServerParams | None = None):
        self.config = config
        self.params = params or ServerParams()
        self.specs = config.seat_specs()
        goalies = tuple(spec.goalie for spec in self.specs)
        self.world = World(self.params, config.num_players, goalies)
        self.perception = Perception(self.params, config.offense, config.defense, fullstate=config.fullstate)
        self._noops = np.array([sanitize(NOOP)[0]] * config.num_players, dtype=np.float64)
        self.referee = Referee(config, self.params)
        self.rng = np.random.default_rng(0)
        self.cycle = 0
        self.status = Outcome.IN_GAME
        self.last_touch: int | None = None
        self.invalid_actions = [0] * config.num_players
        self.last_invalid: list[str | None] = [None] * config.num_players
        self.last_commands = np.zeros((config.num_players, 3))  #: the server command each seat executed last cycle
        self.last_actions = np.zeros((config.num_players, 3))  #: the sanitized HFO action each seat chose
        #: per seat, the ``sim.highlevel.Controller`` that plays its high- and mid-level actions (made
        #: on first use, reset with every trial: DRIBBLE's queued dashes do not outlive it)
        self.controllers: list[Controller | None] = [None] * config.num_players
        self._seen: list[np.ndarray] = []  #: the observations the seats act on this cycle

    # -- trial placement --------------------------------------------------------------------------
    def reset(self, seed: int) -> list[np.ndarray]:
        """Place a new trial from ``seed`` and return every seat's first observation.

        HFO's placement (``HFORef::resetField``, rcssserver ``src/referee.cpp``, rewritten here), with
        numpy's generator in place of the server's mt19937 (the same distributions, not the same
        draws): the ball uniform in the configured ranges; the ten offense cells shuffled; offense
        player k (seat order) on the ball if ``offense_on_ball`` names it (-1: a random one), at
        ``on_ball_offset`` behind the ball, else in cell k: ``ball + offense_cell * (U(0, 1) + offset)``
        on each axis, clipped to the placement area (the on-ball player uses up its cell index too);
        the goalie on the goal line's centre; other defenders uniform in the area in front of the
        goal. Velocities are zero and stamina full (``Player::place``, ``Player::recoverAll``).
        Body angles face the other team's goal (``body_angles="kickoff"``: HFO's first trial; the
        server keeps each player's angle from the end of the previous trial, but a Touchline trial
        draws everything from its own seed, ``sim.trial``, so the angle it would inherit is not known:
        docs/FIDELITY.md, "Placement"), unless ``carry="run"`` and a trial was played before: then
        the angles, necks and beliefs are the last trial's, as in HFO. In the trial's first
        ``start_noops`` cycles ``step`` executes NOOP for every seat, whatever the policies chose, as
        HFO's Python API does after a trial's end."""
        c, g = self.config, PITCH
        self.rng = np.random.default_rng(seed)
        rng = self.rng
        ball = np.array(
            [
                rng.uniform(c.ball_x_min, c.ball_x_max) * g.half_length,
                rng.uniform(c.ball_y_min, c.ball_y_max) * g.half_width,
            ]
        )
        cells = rng.permutation(len(g.offense_cells))
        on_ball = c.offense_on_ball - 1 if c.offense_on_ball >= 0 else int(rng.integers(c.offense))
        y_limit = g.placement_half_width
        players = np.zeros((c.num_players, 2))
        for k in range(c.offense):
            if k == on_ball:
                players[k] = ball[0] - g.on_ball_offset, ball[1]
                continue
            # HFO has ten cells for its ten offense players at most; an 11th (full-pitch loads only) reuses one
            dx, dy = g.offense_cells[cells[k % len(cells)]]
            x = ball[0] + g.offense_cell * (rng.uniform() + dx)
            y = ball[1] + g.offense_cell * (rng.uniform() + dy)
            players[k] = np.clip(x, g.offense_x_min, g.half_length), np.clip(y, -y_limit, y_limit)
        for k in range(c.defense):
            if k == 0:
                players[c.offense] = g.half_length, 0.0
            else:
                players[c.offense + k] = rng.uniform(g.defense_x_min, g.half_length), rng.uniform(-y_limit, y_limit)
        carried = c.carry == "run" and self.perception.cycles > 0
        if carried:
            angles = self.world.body_angle.copy()
        elif c.body_angles == "uniform":
            angles = rng.uniform(-180.0, 180.0, c.num_players)
        else:  # facing the other team's goal, as rcssserver seats teams for the kick-off
            angles = np.array([0.0] * c.offense + [180.0] * c.defense)
        self.world.set_state(ball, (0.0, 0.0), players, angles)
        self.referee.start(ball)
        self.cycle = 0
        self.status = Outcome.IN_GAME
        self.last_touch = None
        self.invalid_actions = [0] * c.num_players
        self.last_invalid = [None] * c.num_players
        self.perception.reset(seed, keep=carried)
        self.perception.update(self.world)
        for controller, spec in zip(self.controllers, self.specs, strict=True):
            if controller is not None:
                controller.reset(spec, carry=c.carry == "run")
        return self._observe()

    def _observe(self) -> list[np.ndarray]:
        self._seen = self.observations()
        return self._seen

    def observations(self) -> list[np.ndarray]:
        if self.config.features == "high":
            return self.perception.high_level(self.world)
        return self.perception.low_level(self.world)

    # -- one cycle -------------------------------------------------------------------------------
    def step(self, actions: Sequence) -> StepResult:
        """Run one cycle with one action per seat (anything; unreadable actions become NOOP and
        are counted) and judge it. A seat's action may be one of HFO's high- or mid-level actions
        (``sim.highlevel.HighLevelAction``, ``MidLevelAction``): the seat's controller plays it as
        this cycle's low-level command (``play_high_level``). Stepping a finished trial raises."""
        if self.status != Outcome.IN_GAME:
            raise RuntimeError("the trial is over: call reset() first")
        if len(actions) != self.config.num_players:
            raise ValueError(f"need {self.config.num_players} actions, got {len(actions)}")
        chosen = np.empty((self.config.num_players, 3))
        views = None
        for index, action in enumerate(actions):
            if isinstance(action, (HighLevelAction, MidLevelAction)):
                if views is None:
                    views = self._seen if self.config.features == "low" else self.perception.low_level(self.world)
                action = self.play_high_level(index, action, views[index])
            clean, reason = sanitize(action)
            self.last_invalid[index] = reason
            if reason is not None:
                self.invalid_actions[index] += 1
            chosen[index] = clean
        self.last_actions = chosen
        if self.cycle < self.config.start_noops:  # HFO's API plays NOOP for every agent
            chosen = self._noops
        # HFO's actions become the server commands its API would send (sim.actions.server_commands)
        return self.step_commands(server_commands(chosen, self.world))

    def play_high_level(self, index: int, action, view: np.ndarray):
        """Seat ``index``'s low-level command for a high- or mid-level action, decided by its
        controller from ``view`` (its low-level features) as HFO's agent decides from librcsc's
        world model: a defender also from what it believes of the other players
        (``sim.highlevel.believed_players``), since its vector lists none of the attackers. An
        action the seat cannot take comes back as the ``InvalidAction`` that says why."""
        controller = self.controllers[index]
        if controller is None:
            controller = self.controllers[index] = Controller(self.specs[index], self.params)
        believed = believed_players(self.perception, index) if index >= self.config.offense else None
        try:
            command = controller.command(action, view, believed, last_ball_position(self.perception, index))
            if controller.look != NO_LOOK:
                self.perception.request_look(index, *controller.look)
            return command
        except ValueError as error:
            return InvalidAction(str(error))

    def step_commands(self, commands: np.ndarray) -> StepResult:
        """``step`` for an (n, 3) array of server commands, executed as they are (a re-simulation
        of ``last_commands``)."""
        self.last_commands = commands
        world = self.world
        world.step(commands, None if self.config.deterministic else self.rng)
        self.cycle += 1
        events = self._judge()
        self.perception.update(world)
        return StepResult(self._observe(), self.status, events)

    def _note_touches(self) -> None:
        """The last player to kick, tackle or catch the ball (for ``last_touch`` and the scorer)."""
        for index in self.world.kicked_by:
            self.last_touch = index

    def _judge(self) -> list[str]:
        """The referee's call on the state after this cycle (``Referee``)."""
        c, world = self.config, self.world
        self._note_touches()
        status = self.referee.judge(self.cycle, world.position[0], world.position[1:])
        events = []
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
    "Referee",
    "StepResult",
    "TURNOVER_TIME",
    "TrialRecord",
    "judge_states",
    "run_trials",
    "trial_seed",
]
