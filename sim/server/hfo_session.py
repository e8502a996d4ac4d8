"""HFO trials behind the match server: ``HFOSession`` hands every trial to a ``sim.trial.TrialLoop``,
so a served trial follows the trial rule that ``sim.hfo.run_trials`` follows (trial ``i`` seeded
``trial_seed(config.seed, i)``, every policy reset with ``seed = trial_seed + seat_index``, a raising
local policy playing NOOP), and speaks HFO's observations and actions on the wire."""

from __future__ import annotations

import base64
import json
from collections.abc import Sequence

from sim.actions import NOOP
from sim.hfo import HFOConfig, HFOGame, Outcome, TrialRecord
from sim.params import ServerParams
from sim.policy import Policy
from sim.server.action_sets import ACTION_SETS, LOW_LEVEL_NAMES, parse_low_level
from sim.server.protocol import BadMessage
from sim.server.session import SeatInfo, Session
from sim.trial import Observer, Trajectory, TrialLoop, cycle_record

OBSERVATION_ENCODINGS = ("json", "f64-base64", "f64")
ACTION_NAMES = LOW_LEVEL_NAMES  #: the low-level set's type names and numbers
parse_action = parse_low_level  #: the ``action`` field in the low-level set (``sim.server.action_sets``)


class HFOSession(Session):
    """HFO trials on one field: seats are the players, offense first (the first defender is the goalie)."""

    kind = "hfo"
    teams = ("offense", "defense")
    action_sets = tuple(ACTION_SETS)  # "low" first: the default
    idle_action = NOOP
    idle_name = "NOOP"
    bundle_encodings = ("f64",)

    def __init__(
        self,
        config: HFOConfig,
        params: ServerParams | None = None,
        *,
        record_trajectories: bool = False,
        observers: Sequence[Observer] = (),
    ):
        """``record_trajectories`` keeps every frame in the records; ``observers`` (``sim.trial``)
        see every trial served, as they would an in-process run's."""
        self.config, self.params = config, params
        self.loop = TrialLoop(HFOGame(config, params), [*([Trajectory()] if record_trajectories else []), *observers])
        self.game = self.loop.game
        self.seats = [SeatInfo(spec.team, spec.unum, spec.goalie) for spec in self.game.specs]
        self.trials = config.trials
        self.record_trajectories = record_trajectories

    def warm_up(self) -> None:
        # a few cycles of a throwaway game: the engine's compiled helpers take seconds to load in a
        # fresh process, which the first served cycle would otherwise spend with every agent waiting
        loop = TrialLoop(HFOGame(self.config, self.params))
        _, observations = loop.begin(0)
        for _ in range(3):
            loop.step([NOOP] * len(observations))

    def encoding(self, requested) -> str:
        encoding = "json" if requested is None else requested
        if encoding not in OBSERVATION_ENCODINGS:
            raise BadMessage(
                "wrong_schema", f"observation_encoding must be one of {OBSERVATION_ENCODINGS}, got {encoding!r:.40}"
            )
        return encoding

    def join_fields(self, index: int, action_set: str, encoding: str = "") -> dict:
        spec = self.game.specs[index]
        return {
            "side": "left" if spec.team == "offense" else "right",
            "observation": {
                "features": spec.features,
                "size": spec.observation_size,
                "teammates": spec.teammates,
                "opponents": spec.opponents,
            },
            "action_set": action_set,
            **ACTION_SETS[action_set].describe(spec),
        }

    def begin(self, trial: int) -> tuple[int, list]:
        return self.loop.begin(trial)

    def reset_policy(self, policy: Policy, index: int, seed: int) -> None:
        if seed != self.loop.seed:
            raise ValueError(f"seed {seed} is not the seed of the trial begun ({self.loop.seed})")
        self.loop.reset_policy(policy, index)

    def act(self, policy: Policy, observation) -> object:
        return self.loop.act(policy, observation)

    def parse_action(self, value, seat) -> object:
        return ACTION_SETS[seat.action_set or "low"].parse(value, self.game.specs[seat.index])

    def step(self, actions: list) -> tuple[list, str, object]:
        """One cycle; a seat's high- or mid-level action is played by its controller in the game
        (``HFOGame.play_high_level``), exactly as in-process."""
        result = self.loop.step(actions)
        return result.observations, result.status.name, result.events

    def encode(self, seat, head: str, seed: int, observation) -> tuple[bytes, bytes]:
        encoding, seat_seed = seat.encoding, seed + seat.index  # what TrialLoop.reset_policy gives a local policy
        if encoding == "f64":  # the vector's bytes are the payload, the JSON head rides in the attachment
            return observation.astype("<f8", copy=False).tobytes(), f"{head}{seat_seed}}}".encode()
        if encoding == "f64-base64":  # ~1 us instead of ~60 us for json.dumps of 68 floats
            text = base64.b64encode(observation.astype("<f8", copy=False).tobytes()).decode("ascii")
            return f'{head}{seat_seed},"obs_f64":"{text}"}}'.encode(), b""
        return f'{head}{seat_seed},"obs":{json.dumps(observation.tolist())}}}'.encode(), b""

    def encode_bundle(self, seats, head: str, seed: int, observations) -> tuple[list, bytes]:
        # every seat's "f64" vector; the header lists the seats, their seeds and their vectors' lengths
        parts = [observations[seat.index].astype("<f8", copy=False).tobytes() for seat in seats]
        indices = ",".join(str(seat.index) for seat in seats)
        seeds = ",".join(str(seed + seat.index) for seat in seats)
        sizes = ",".join(str(len(part) // 8) for part in parts)
        return parts, f'{head}[{seeds}],"seats":[{indices}],"sizes":[{sizes}]}}'.encode()

    def record(self, trial: int, seed: int) -> TrialRecord:
        if (trial, seed) != (self.loop.trial, self.loop.seed):
            raise ValueError(f"trial {trial} (seed {seed}) is not the trial begun ({self.loop.trial})")
        return self.loop.finish()

    def cycle_record(self, trial, cycle, status, events, actions, late) -> dict:
        # the commands the game executed: the actions played, sanitized
        return cycle_record(self.game, trial, status, events, late)


__all__ = ["ACTION_NAMES", "OBSERVATION_ENCODINGS", "HFOSession", "Outcome", "parse_action"]
