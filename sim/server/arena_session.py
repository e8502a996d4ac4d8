"""Navigation arena rounds behind the match server: one seat, grey frames as raw bytes, integer actions.

``ArenaSession`` plays a navigation env (``sim.arenas``: the grid or a first-person room task)
round after round: round ``i`` is the env reset with ``seed = trial_seed(config.seed, i)``, so a
session whose remote agent plays the same policy on the same actions sees exactly the frames of an
in-process run (``env.reset(seed=trial_seed(seed, i))`` then ``env.step`` per action).

An arena has no action that does nothing, so a cycle without an action (a late or departed agent
with no fallback policy) is not played: the server sends the same observation again, and the round
waits for an action (docs/PROTOCOL.md, "Arena sessions").
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from sim.arenas import ENV_IDS, envs
from sim.arenas.grid import GridAction, checked_action
from sim.arenas.tasks import Outcome as TaskOutcome
from sim.arenas.tasks import RoomAction
from sim.config import ConfigError, from_mapping
from sim.hfo import trial_seed
from sim.policy import Policy
from sim.server.protocol import PLAYING, BadMessage
from sim.server.session import SeatInfo, Session

#: round statuses on the wire (``IN_GAME`` while a round runs, as in HFO sessions)
SUCCESS, FAILURE, TIMEOUT = "SUCCESS", "FAILURE", "TIMEOUT"
#: a room task's outcome -> the round's status
STATUS_OF = {
    TaskOutcome.SUCCESS: SUCCESS,
    TaskOutcome.TIME: TIMEOUT,
    TaskOutcome.LEFT_LINE: FAILURE,
    TaskOutcome.WRONG_OBJECT: FAILURE,
}
FRAME_ENCODING = "frame-bytes"  #: the frame is the zenoh payload, the JSON header its attachment
#: encodings a join request may name; an arena seat always gets its frames as bytes
ACCEPTED_ENCODINGS = (None, "json", "f64-base64", "f64", FRAME_ENCODING)


@dataclass(frozen=True)
class ArenaConfig:
    """The ``[arena]`` table of a server config."""

    task: str = "touchline/Grid-v0"  #: a sim.arenas env id (touchline/RoomFlag-v0, ...) or its short name (RoomFlag)
    size: int = 0  #: grid only: N (0: the id's size, else 5)
    start: int = 0  #: grid only: the start cell (0: cell 1)
    target: int = 0  #: grid only: the target cell (0: N*N - 1)
    step_limit: int = 0  #: moves (grid) or frames (rooms) before a round times out (0: the task's)
    rounds: int = 10  #: rounds to play
    seed: int = 0  #: round i is seeded trial_seed(seed, i)

    def __post_init__(self):
        task = self.task if self.task.startswith("touchline/") else f"touchline/{self.task}-v0"
        if task not in ENV_IDS:
            short = ", ".join(name.removeprefix("touchline/").removesuffix("-v0") for name in ENV_IDS)
            raise ConfigError(f"[arena] unknown task {self.task!r}; known: {', '.join(ENV_IDS)} (or {short})")
        object.__setattr__(self, "task", task)
        grid = ENV_IDS[task][0] == "GridEnv"
        problems = []
        for name in ("size", "start", "target", "step_limit"):
            value = getattr(self, name)
            if value < 0:
                problems.append(f"{name} must be >= 0, got {value}")
            if value and not grid and name != "step_limit":
                problems.append(f"{name} is a grid option; {task} has none")
        if self.size and "size" in ENV_IDS[task][1] and self.size != ENV_IDS[task][1]["size"]:
            problems.append(f"{task} is {ENV_IDS[task][1]['size']} x {ENV_IDS[task][1]['size']}; size = {self.size}")
        if self.rounds < 0:
            problems.append(f"rounds must be >= 0, got {self.rounds}")
        if problems:
            raise ConfigError("[arena] " + "; ".join(problems))

    @classmethod
    def from_mapping(cls, values: dict, where: str = "[arena]") -> ArenaConfig:
        return from_mapping(cls, values, where)

    @property
    def grid(self) -> bool:
        return ENV_IDS[self.task][0] == "GridEnv"

    def env_kwargs(self) -> dict:
        """The keyword arguments that ``gymnasium.make(self.task, **kwargs)`` takes for this arena."""
        if self.grid:
            names = {"size": "size", "start": "start", "target": "target", "step_limit": "max_steps"}
        else:
            names = {"step_limit": "max_frames"}
        return {keyword: getattr(self, name) for name, keyword in names.items() if getattr(self, name)}


def make_arena_env(task: str, kwargs: dict | None = None):
    """The env of an arena id with ``kwargs`` (no Gymnasium wrappers: the server checks actions itself)."""
    class_name, base = ENV_IDS[task]
    return getattr(envs, class_name)(**{**base, **(kwargs or {})})


@dataclass
class ArenaRecord:
    """What a round ended with: the status, the task's own outcome, moves, return and (disks) score."""

    trial: int
    seed: int
    outcome: str  #: SUCCESS, FAILURE or TIMEOUT
    task_outcome: str  #: the task's name for it: success, time, left_line, wrong_object
    steps: int
    total_reward: float
    score: int | None = None  #: disks eaten (the disks task only)

    def summary(self) -> dict:
        return {
            "trial": self.trial,
            "seed": self.seed,
            "outcome": self.outcome,
            "task_outcome": self.task_outcome,
            "steps": self.steps,
            "return": self.total_reward,
            "score": self.score,
        }


class ArenaSession(Session):
    """One seat in a navigation arena, round after round."""

    kind = "arena"
    teams = ("arena",)
    idle_action = None  # no action does nothing in an arena: a cycle without one is not played
    idle_name = "nothing (the round waits)"

    def __init__(self, config: ArenaConfig):
        self.config = config
        self.env = make_arena_env(config.task, config.env_kwargs())
        self.grid = config.grid
        self.action_names = [a.name for a in (GridAction if self.grid else RoomAction)]
        self.seats = [SeatInfo("arena", 1)]
        self.trials = config.rounds
        self.shape = tuple(self.env.observation_space.shape)
        self._reward = 0.0
        self._result: dict | None = None
        self._begin_round(0, 0)

    def _begin_round(self, trial: int, seed: int) -> None:
        self.trial, self.seed = trial, seed
        self.steps, self.total_reward, self._reward, self._result = 0, 0.0, 0.0, None
        self.info: dict = {}

    @property
    def engine(self):
        """The arena's engine (``GridWorld`` or ``RoomArena``): what the navigation teachers read."""
        return self.env.engine

    # -- the wire --------------------------------------------------------------------------------
    def encoding(self, requested) -> str:
        if requested not in ACCEPTED_ENCODINGS:
            raise BadMessage(
                "wrong_schema",
                f"observation_encoding must be one of {ACCEPTED_ENCODINGS[1:]}, got "
                f"{requested!r:.40} (an arena seat always gets its frames as bytes)",
            )
        return FRAME_ENCODING

    def join_fields(self, index: int, action_set: str, encoding: str = "") -> dict:
        height, width = self.shape
        return {
            "observation": {
                "kind": "frame",
                "shape": [height, width],
                "dtype": "uint8",
                "order": "C",
                "bytes": height * width,
                "encoding": FRAME_ENCODING,
            },
            "actions": {name: value for value, name in enumerate(self.action_names)},
            "arena": {
                "task": self.config.task,
                "kwargs": self.config.env_kwargs(),
                "rounds": self.config.rounds,
                "seed": self.config.seed,
            },
        }

    def parse_action(self, value, seat=None) -> int:
        count = len(self.action_names)
        valid = f"valid actions are 0..{count - 1} ({', '.join(f'{i} {n}' for i, n in enumerate(self.action_names))})"
        if isinstance(value, str):
            if value.upper() not in self.action_names:
                raise BadMessage("unknown_action", f"unknown action {value!r:.40}; {valid}")
            return self.action_names.index(value.upper())
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise BadMessage(
                "wrong_type", f"'action' must be an integer, got {type(value).__name__} {value!r:.40}; {valid}"
            )
        if isinstance(value, float):
            if not math.isfinite(value):
                raise BadMessage("not_finite", f"'action' must be a finite integer, got {value}; {valid}")
            raise BadMessage("wrong_type", f"'action' must be an integer, got the number {value!r}; {valid}")
        if not 0 <= value < count:
            raise BadMessage("unknown_action", f"action {value} is out of range: {valid}")
        return value

    def encode(self, seat, head: str, seed: int, observation) -> tuple[bytes, bytes]:
        # the frame's bytes are the payload; the JSON header travels beside it in the attachment
        header = f'{head}{seed},"reward":{self._reward!r}'
        if self._result is not None:
            header += f',"result":{json.dumps(self._result)}'
        return observation.tobytes(), (header + "}").encode()

    # -- the game --------------------------------------------------------------------------------
    def begin(self, trial: int) -> tuple[int, list]:
        seed = trial_seed(self.config.seed, trial)
        self._begin_round(trial, seed)
        frame, self.info = self.env.reset(seed=seed)
        return seed, [frame]

    def reset_policy(self, policy: Policy, index: int, seed: int) -> None:
        policy.reset(None, seed=seed)

    def act(self, policy: Policy, observation) -> int:
        # a local policy is the operator's own code: an invalid action stops the session with its error
        return checked_action(policy.act(observation), len(self.action_names))

    def step(self, actions: list) -> tuple[list, str, object]:
        frame, reward, terminated, truncated, self.info = self.env.step(actions[0])
        self.steps += 1
        self._reward = float(reward)
        self.total_reward += self._reward
        status = PLAYING
        if terminated or truncated:
            if self.grid:
                status, task_outcome = (SUCCESS, TaskOutcome.SUCCESS) if terminated else (TIMEOUT, TaskOutcome.TIME)
            else:
                task_outcome = self.info["outcome"]
                status = STATUS_OF[task_outcome]
            self._result = self._record(status, task_outcome).summary()
        return [frame], status, self.info

    def _record(self, status: str, task_outcome: str) -> ArenaRecord:
        score = int(self.info["disks_eaten"]) if self.config.task == "touchline/RoomDisks-v0" else None
        return ArenaRecord(self.trial, self.seed, status, task_outcome, self.steps, self.total_reward, score)

    def record(self, trial: int, seed: int) -> ArenaRecord:
        result = self._result
        return ArenaRecord(
            trial, seed, result["outcome"], result["task_outcome"], result["steps"], result["return"], result["score"]
        )

    def cycle_record(self, trial, cycle, status, events, actions, late) -> dict:
        record = {
            "trial": trial,
            "cycle": cycle,
            "status": status,
            "late": late,
            "actions": list(actions),
            "reward": self._reward,
            "info": {key: _plain(value) for key, value in self.info.items()},
        }
        engine = self.engine
        if not self.grid:
            record.update(position=np.array(engine.position, dtype=np.float64), heading=float(engine.heading))
        return record


def _plain(value):
    """``value`` as JSON can carry it (the envs' info holds numpy numbers and tuples)."""
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


__all__ = [
    "ArenaConfig",
    "ArenaRecord",
    "ArenaSession",
    "FAILURE",
    "FRAME_ENCODING",
    "SUCCESS",
    "TIMEOUT",
    "make_arena_env",
]
