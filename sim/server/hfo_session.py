"""HFO trials behind the match server: ``HFOSession`` plays an ``HFOGame`` exactly as
``sim.hfo.run_trials`` does (trial ``i`` seeded ``trial_seed(config.seed, i)``, every policy reset
with ``seed = trial_seed + seat_index``), and speaks HFO's observations and actions on the wire."""

from __future__ import annotations

import base64
import json
import math

import numpy as np

from sim.actions import NOOP, Action, ActionType, sanitize
from sim.hfo import HFOConfig, HFOGame, Outcome, TrialRecord, _safe_act, _Trajectory, trial_seed
from sim.params import ServerParams
from sim.policy import Policy
from sim.server.protocol import BadMessage
from sim.server.session import SeatInfo, Session

OBSERVATION_ENCODINGS = ("json", "f64-base64")
ACTION_NAMES = {kind.name: int(kind) for kind in ActionType}


def parse_action(value) -> list:
    """The ``action`` field: ``[type, power, direction]`` (power and direction optional), type an
    integer 0..5 or its name. Returns ``[type, power, direction]`` with the numbers as sent."""
    if isinstance(value, (int, str)) and not isinstance(value, bool):
        value = [value]
    if not isinstance(value, list) or not 1 <= len(value) <= 3:
        raise BadMessage("wrong_type", f"'action' must be a list [type, power, direction], got {value!r:.60}")
    kind = value[0]
    if isinstance(kind, str):
        if kind.upper() not in ACTION_NAMES:
            raise BadMessage("unknown_action", f"unknown action type {kind!r:.40}; known: {', '.join(ACTION_NAMES)}")
        kind = ACTION_NAMES[kind.upper()]
    elif isinstance(kind, bool) or not isinstance(kind, int):
        raise BadMessage("wrong_type", f"action type must be an integer 0..5 or a name, got {kind!r:.40}")
    elif not 0 <= kind < len(ACTION_NAMES):
        raise BadMessage("unknown_action", f"unknown action type {kind} (0..5: {' '.join(ACTION_NAMES)})")
    numbers = [0.0, 0.0]
    for position, name in ((1, "power"), (2, "direction")):
        if len(value) > position:
            number = value[position]
            if isinstance(number, bool) or not isinstance(number, (int, float)):
                raise BadMessage("wrong_type", f"{name} must be a number, got {number!r:.40}")
            if not math.isfinite(number):
                raise BadMessage("not_finite", f"{name} must be finite, got {number}")
            numbers[position - 1] = float(number)
    return [kind, numbers[0], numbers[1]]


class HFOSession(Session):
    """HFO trials on one field: seats are the players, offense first (the first defender is the goalie)."""

    kind = "hfo"
    teams = ("offense", "defense")
    idle_action = NOOP
    idle_name = "NOOP"

    def __init__(self, config: HFOConfig, params: ServerParams | None = None, *, record_trajectories: bool = False):
        self.config = config
        self.game = HFOGame(config, params)
        self.seats = [SeatInfo(spec.team, spec.unum, spec.goalie) for spec in self.game.specs]
        self.trials = config.trials
        self.record_trajectories = record_trajectories
        self._trajectory: _Trajectory | None = None

    def encoding(self, requested) -> tuple[str, bool]:
        encoding = "json" if requested is None else requested
        if encoding not in OBSERVATION_ENCODINGS:
            raise BadMessage(
                "wrong_schema", f"observation_encoding must be one of {OBSERVATION_ENCODINGS}, got {encoding!r:.40}"
            )
        return encoding, encoding == "f64-base64"

    def join_fields(self, index: int) -> dict:
        spec = self.game.specs[index]
        return {
            "side": "left" if spec.team == "offense" else "right",
            "observation": {
                "features": spec.features,
                "size": spec.observation_size,
                "teammates": spec.teammates,
                "opponents": spec.opponents,
            },
            "actions": ACTION_NAMES,
        }

    def begin(self, trial: int) -> tuple[int, list]:
        seed = trial_seed(self.config.seed, trial)
        observations = self.game.reset(seed)
        self._trajectory = _Trajectory(self.game) if self.record_trajectories else None
        return seed, observations

    def reset_policy(self, policy: Policy, index: int, seed: int) -> None:
        policy.reset(self.game.specs[index], seed=seed + index)

    def act(self, policy: Policy, observation) -> object:
        return _safe_act(policy, observation)

    def parse_action(self, value) -> Action:
        return Action(*parse_action(value))  # an Action takes sanitize's fast path

    def step(self, actions: list) -> tuple[list, str, object]:
        result = self.game.step(actions)
        if self._trajectory is not None:
            self._trajectory.add(self.game, actions)
        return result.observations, result.status.name, result.events

    def publish(self, seat, head: str, seed: int, observation) -> None:
        if seat.binary:  # ~1 us instead of ~60 us for json.dumps of 68 floats
            text = base64.b64encode(observation.astype("<f8", copy=False).tobytes()).decode("ascii")
            seat.publisher_obs.put(f'{head}{seed + seat.index},"obs_f64":"{text}"}}')
        else:
            seat.publisher_obs.put(f'{head}{seed + seat.index},"obs":{json.dumps(observation.tolist())}}}')

    def record(self, trial: int, seed: int) -> TrialRecord:
        record = self.game.record(trial, seed)
        if self._trajectory is not None:
            record.trajectory = self._trajectory.arrays()
        return record

    def cycle_record(self, trial, cycle, status, events, actions, late) -> dict:
        return {
            "trial": trial,
            "cycle": cycle,
            "status": status,
            "events": events,
            "late": late,
            "actions": np.array([sanitize(a)[0] for a in actions], dtype=np.float64),
            **self.game.snapshot(),
        }


__all__ = ["ACTION_NAMES", "OBSERVATION_ENCODINGS", "HFOSession", "Outcome", "parse_action"]
