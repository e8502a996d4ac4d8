"""Match logs: every trial kept as the source of truth for replays, in a versioned format of ours.

A match log file is an ``.npz`` (stored; deflated at level 1 with ``write(compress=True)``)
holding one or more trials of one line-up. Its
``header`` entry is UTF-8 JSON::

    {"format": "touchline-matchlog", "schema_version": 2, "writer": {"touchline": ..., "rerun_sdk": ...},
     "hfo": {HFOConfig fields}, "server": {ServerParams fields},
     "seats": [{"team", "unum", "goalie", "policy"}, ...],
     "trials": [{"trial", "seed", "outcome", "cycles", "scorer", "last_touch", "invalid_actions": [per seat],
                 "events": [[cycle, text], ...], "state_digest": sha256 hex,
                 "frame_offset": first row in the frame arrays, "action_offset": first row in actions}, ...]}

and five arrays holding every trial of the file one after the other (trial ``k`` owns
``cycles + 1`` frame rows from its ``frame_offset`` and ``cycles`` action rows from its
``action_offset``; five arrays a file, not five a trial, keep writing cheap):

- ``actions``  (cycles, seats, 3) float64: the server command each seat executed each cycle;
- ``ball``     (cycles + 1, 4) float32: ball x, y, vx, vy after each cycle (row 0: the placement);
- ``players``  (cycles + 1, seats, 4) float32: player x, y, vx, vy;
- ``body``     (cycles + 1, seats) float32: body angles in degrees;
- ``stamina``  (cycles + 1, seats) float32.

Schema version 1 (still read) kept the same arrays per trial, named ``t{k}.<name>``.

Re-simulation needs only the header and ``actions``: ``HFOGame.reset(seed)`` and
``step_commands(actions[t])`` reproduce the trial, and ``state_digest`` (a SHA-256 over the float64
state after every cycle, taken once at the trial's end over the rows kept in a preallocated array)
proves it bit for bit. The float32 arrays are for re-rendering.
``Recorder`` makes a trial's log as an observer of the trial loop (``sim.trial.TrialLoop``), the
same whether the trial is played in-process (``play_trials``) or served (``league.remote``).
Schema changes bump ``SCHEMA_VERSION``; readers refuse versions they do not know.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

import numpy as np

from sim.hfo import HFOConfig, HFOGame, Outcome, StepResult, TrialRecord
from sim.params import ConfigError, ServerParams
from sim.policy import Policy
from sim.trial import Observer, TrialLoop

FORMAT = "touchline-matchlog"
SCHEMA_VERSION = 2
READABLE_VERSIONS = (1, 2)
COMPRESS_LEVEL = 1  #: zlib level of match-log files written with compress=True
ARRAYS = ("actions", "ball", "players", "body", "stamina")


def _package_version(name: str) -> str | None:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


@dataclass
class TrialLog:
    """One trial as played: its record, per-seat invalid-action counts, events and arrays."""

    record: TrialRecord
    invalid_actions: list[int]
    events: list[tuple[int, str]] = field(default_factory=list)
    state_digest: str = ""
    arrays: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    late: list[int] = field(default_factory=list)  #: per seat: cycles a remote seat missed its deadline


class Recorder(Observer):
    """The match-log observer of a ``sim.trial.TrialLoop``: a ``TrialLog`` per trial in ``logs``.

    It keeps the float64 state after every cycle in one preallocated array (a row a cycle, no
    allocation on the hot path) and digests the rows once, when the trial ends: the same bytes in
    the same order as a per-cycle digest, at a fraction of the cost. One recorder serves all the
    trials of a loop. ``states=False`` keeps the events and per-seat invalid counts only (no digest,
    no arrays: logging off, for measuring what logging costs); ``keep_arrays=False`` keeps the
    digest but not the arrays."""

    def __init__(self, *, keep_arrays: bool = True, states: bool = True):
        self.keep, self.track = keep_arrays, states
        self.logs: list[TrialLog] = []
        self.events: list[tuple[int, str]] = []
        self.game: HFOGame | None = None
        self.rows = 0

    def _allocate(self, game: HFOGame) -> None:
        self.game = game
        world = game.world
        self.seats = len(world.body_angle)
        # views of the world's state arrays (updated in place every cycle, never replaced)
        self.parts = (world.position.reshape(-1), world.velocity.reshape(-1), world.body_angle, world.stamina)
        width = sum(part.size for part in self.parts)
        # a trial ends by frames_per_trial at the latest; the arrays grow if a config allows more
        rows = max(game.config.frames_per_trial, game.config.untouched_time, 1) + 2
        self.states = np.empty((rows, width))
        self.commands = np.empty((rows, self.seats, 3))

    def begin(self, loop: TrialLoop) -> None:
        self.events = []
        if self.track:
            if loop.game is not self.game:
                self._allocate(loop.game)
            # the first row is the placement
            np.concatenate(self.parts, out=self.states[0])
            self.rows = 1

    def cycle(self, loop: TrialLoop, result: StepResult) -> None:
        game = loop.game
        cycle = game.cycle
        if self.track:
            # the hot path: the row after cycle c is states[c]; its commands are commands[c - 1]
            if cycle == len(self.states):
                self.states = np.concatenate((self.states, np.empty_like(self.states)))
                self.commands = np.concatenate((self.commands, np.empty_like(self.commands)))
            np.concatenate(self.parts, out=self.states[cycle])
            if self.keep:
                self.commands[cycle - 1] = game.last_commands
            self.rows = cycle + 1
        for text in result.events:
            self.events.append((cycle, text))

    def end(self, loop: TrialLoop, record: TrialRecord) -> None:
        self.logs.append(
            TrialLog(
                record=record,
                invalid_actions=list(loop.game.invalid_actions),
                events=self.events,
                state_digest=self.digest() if self.track else "",
                arrays=self.arrays() if self.track else {},
            )
        )

    def digest(self) -> str:
        return hashlib.sha256(self.states[: self.rows]).hexdigest()

    def arrays(self) -> dict[str, np.ndarray]:
        if not self.keep:
            return {}
        return state_arrays(self.states[: self.rows], self.seats, self.commands[: self.rows - 1].copy())


def state_arrays(states: np.ndarray, seats: int, actions: np.ndarray) -> dict[str, np.ndarray]:
    """A trial's match-log arrays from its float64 state rows (the digested layout) and actions."""
    bodies = seats + 1
    position = states[:, : 2 * bodies].reshape(-1, bodies, 2)
    velocity = states[:, 2 * bodies : 4 * bodies].reshape(-1, bodies, 2)
    return {
        "actions": actions,
        "ball": np.concatenate((position[:, 0], velocity[:, 0]), axis=1).astype(np.float32),
        "players": np.concatenate((position[:, 1:], velocity[:, 1:]), axis=2).astype(np.float32),
        "body": states[:, 4 * bodies : 4 * bodies + seats].astype(np.float32),
        "stamina": states[:, 4 * bodies + seats :].astype(np.float32),
    }


def play_trials(
    config: HFOConfig,
    policies: Sequence[Policy],
    trials: Sequence[int],
    *,
    params: ServerParams | None = None,
    keep_arrays: bool = True,
    record: bool = True,
) -> list[TrialLog]:
    """Play the given trial indices of ``config`` under the trial rule of ``sim.trial`` (the same
    trials as ``sim.hfo.run_trials(first_trial=k, trials=1)``), keeping what a match log needs.

    One ``HFOGame`` serves all the trials: its reset places every trial in a fresh pymunk space
    (``World.set_state``), so no contact state or spatial-index order survives from one trial into
    the next; a trial depends on its seed alone, not on the batch it ran in (the re-simulation
    test, which replays every trial on a new game, checks it bit for bit). ``record=False`` keeps
    no digest and no arrays: the same trials with logging off, for measuring what logging costs."""
    recorder = Recorder(keep_arrays=keep_arrays, states=record)
    loop = TrialLoop(HFOGame(config, params), [recorder])
    loop.check_policies(policies)
    for trial in trials:
        loop.play(trial, policies)
    return recorder.logs


def resimulate(config: HFOConfig, params: ServerParams, seed: int, actions: np.ndarray) -> tuple[TrialRecord, str]:
    """Replay stored commands from a trial's seed; returns the record and the state digest."""
    recorder = Recorder(keep_arrays=False)
    loop = TrialLoop(HFOGame(config, params), [recorder])
    loop.start(-1, seed)
    for commands in actions:
        if loop.game.status != Outcome.IN_GAME:
            break
        loop.step_commands(np.asarray(commands, dtype=np.float64))
    loop.finish()
    return recorder.logs[-1].record, recorder.logs[-1].state_digest


# -- files ------------------------------------------------------------------------------------------
def write(
    path: str | Path,
    config: HFOConfig,
    params: ServerParams,
    seat_policies: Sequence[str],
    logs: Sequence[TrialLog],
    extra: dict | None = None,
    *,
    compress: bool = False,
) -> Path:
    """Write trials to a match log file atomically (a temporary file, then a rename). Tournaments
    write uncompressed (a trial's worker pays for every byte it deflates: level 1 costs about 4% of
    the trials' time, storing under 1%, for files about 1.6 times larger); ``compress=True``
    deflates at level 1."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    seats = [
        {"team": spec.team, "unum": spec.unum, "goalie": spec.goalie, "policy": name}
        for spec, name in zip(config.seat_specs(), seat_policies, strict=True)
    ]
    header = {
        "format": FORMAT,
        "schema_version": SCHEMA_VERSION,
        "writer": {"touchline": _package_version("touchline"), "rerun_sdk": _package_version("rerun-sdk")},
        "hfo": dataclasses.asdict(config),
        "server": dataclasses.asdict(params),
        "seats": seats,
        "trials": [],
        **(extra or {}),
    }
    pieces: dict[str, list[np.ndarray]] = {name: [] for name in ARRAYS}
    frames = steps = 0
    for log in logs:
        entry = log.record.summary()
        entry.update(
            invalid_actions=log.invalid_actions, events=[list(e) for e in log.events], state_digest=log.state_digest
        )
        if log.arrays:
            entry.update(frame_offset=frames, action_offset=steps)
            frames += len(log.arrays["ball"])
            steps += len(log.arrays["actions"])
            for name in ARRAYS:
                pieces[name].append(log.arrays[name])
        header["trials"].append(entry)
    arrays = {name: np.concatenate(parts) for name, parts in pieces.items() if parts}
    arrays["header"] = np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)
    temporary = path.with_name(path.name + f".tmp{os.getpid()}")
    # an .npz as numpy writes it; deflate level 1 takes a third of numpy's default level's time for
    # files a few percent larger (float trajectories compress little past that)
    method = zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED
    with zipfile.ZipFile(temporary, "w", method, compresslevel=COMPRESS_LEVEL if compress else None) as archive:
        for name, array in arrays.items():
            with archive.open(f"{name}.npy", "w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.asanyarray(array), allow_pickle=False)
    os.replace(temporary, path)
    return path


@dataclass
class StoredTrial:
    """One trial read back from a match log."""

    header: dict
    info: dict
    arrays: dict[str, np.ndarray]

    @property
    def config(self) -> HFOConfig:
        return HFOConfig(**self.header["hfo"])

    @property
    def params(self) -> ServerParams:
        return ServerParams(**self.header["server"])


class MatchLog:
    """A match log file opened for reading: ``header``, ``trials`` (their numbers), ``trial(k)``."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        try:
            self._npz = np.load(self.path, allow_pickle=False)
            self.header = json.loads(self._npz["header"].tobytes().decode())
        except FileNotFoundError as error:
            raise ConfigError(f"{self.path}: no such match log") from error
        except (OSError, ValueError, KeyError) as error:
            raise ConfigError(f"{self.path}: not a Touchline match log ({error})") from error
        if self.header.get("format") != FORMAT:
            raise ConfigError(f"{self.path}: not a Touchline match log (format {self.header.get('format')!r})")
        version = self.header.get("schema_version")
        if version not in READABLE_VERSIONS:
            raise ConfigError(
                f"{self.path}: match log schema version {version}; this Touchline reads "
                f"versions {', '.join(map(str, READABLE_VERSIONS))}"
            )
        self._info = {entry["trial"]: entry for entry in self.header["trials"]}
        self._arrays: dict[str, np.ndarray] = {}  # an npz entry is decompressed on every access: once here

    @property
    def trials(self) -> list[int]:
        return list(self._info)

    def trial(self, number: int) -> StoredTrial:
        if number not in self._info:
            raise ConfigError(f"{self.path}: no trial {number} (it holds {', '.join(map(str, self._info))})")
        info = self._info[number]
        if self.header["schema_version"] == 1:
            prefix = f"t{number}."
            arrays = {name[len(prefix) :]: self._npz[name] for name in self._npz.files if name.startswith(prefix)}
            return StoredTrial(self.header, info, arrays)
        arrays = {}
        if "frame_offset" in info:
            for name in ARRAYS:
                if name not in self._arrays:
                    self._arrays[name] = self._npz[name]
                first, count = (
                    (info["action_offset"], info["cycles"])
                    if name == "actions"
                    else (info["frame_offset"], info["cycles"] + 1)
                )
                arrays[name] = self._arrays[name][first : first + count]
        return StoredTrial(self.header, info, arrays)

    def close(self) -> None:
        self._npz.close()

    def __enter__(self) -> MatchLog:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


__all__ = [
    "ARRAYS",
    "FORMAT",
    "READABLE_VERSIONS",
    "SCHEMA_VERSION",
    "MatchLog",
    "Recorder",
    "StoredTrial",
    "TrialLog",
    "play_trials",
    "resimulate",
    "state_arrays",
    "write",
]
