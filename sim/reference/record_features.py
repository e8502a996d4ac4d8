"""Record HFO's low-level feature vectors with the server's state they were computed from.

A short run in the real HFO: ``Chaser`` (below) plays every offense agent seat, Touchline's goalie
(``teachers.Goalie``) the defense's goalie seat when it is an agent, HFO's agent2d npcs the rest.
Every state an agent's ``getState()`` gave is kept with the game log's show (``sim.reference.rcg``)
of the cycle it describes, so that a test can put Touchline's world into that state and compare its
own vector for that seat index by index (``tests/test_fidelity_features.py``). Regenerate the
committed recordings with::

    python -m sim.reference.record_features --hfo-dir DIR            # all of RECORDINGS
    python -m sim.reference.record_features --hfo-dir DIR --only 2v2

Alignment: a state names no cycle, but in sync mode each ``getState()`` is one server cycle, so
``state_cycles`` counts them from each trial's start in the server's trial log (the run's first
trial from its second cycle, later ones from their third: HFO's API plays the first cycles itself).
Under ``--fullstate`` the count is checked: Touchline reproduces every state's self features from
the show it names (``self_mismatch``, tests/test_fidelity_features.py). The noisy recording
(``1v1_noisy``) is aligned the same way; its vectors come from the agents' own sight and world model.

The file holds every show of the run: ``ball`` (T, 4: x, y, vx, vy), ``players`` (T, N, 9 in
Touchline's seat order: x, y, vx, vy, body, neck, stamina, state bits, view width), ``cycles`` (T)
and ``playmodes`` (T); for each agent seat s, ``features_s`` (HFO's vectors), ``rows_s`` (the show of
each), ``actions_s`` (what the agent chose in the state) and ``trials_s``; and ``meta`` (the options,
the seats and the server's trial log). docs/FIDELITY.md, Features.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import teachers
from sim.actions import NOOP, Dash, Kick, Turn, sanitize
from sim.hfo import HFOConfig, HFOGame
from sim.policy import Policy, SeatSpec
from sim.reference.driver import options_for, run_trials_in_hfo
from sim.reference.golden import GOLDEN_DIR
from sim.reference.rcg import parse_rcg

#: the indices that depend on the agent's own state only (stamina, landmarks, edges)
SELF_INDICES = np.r_[7, 13:50]


@dataclass(frozen=True)
class Recording:
    """One committed recording: a game and which seats Touchline's policies play."""

    name: str
    offense: int
    defense: int
    goalie_agent: bool  #: Touchline's goalie plays the defense's goalie seat (else agent2d's)
    trials: int
    seed: int
    fullstate: bool = True  #: with --deterministic; else noise on and the agents' own sight
    offense_policy: str = "chaser"  #: ``Chaser`` or a name of ``teachers.make``

    @property
    def path(self) -> Path:
        return GOLDEN_DIR / "features" / f"lowlevel_{self.name}.npz"


RECORDINGS = {
    r.name: r
    for r in (
        Recording("1v1", 1, 1, goalie_agent=True, trials=6, seed=7),
        Recording("2v2", 2, 2, goalie_agent=True, trials=5, seed=11),
        Recording("1v1_noisy", 1, 1, goalie_agent=True, trials=8, seed=13, fullstate=False, offense_policy="teacher"),
    )
}


class Chaser(Policy):
    """Runs at the ball and shoots at the goal's centre, from the low-level features alone; every
    9th cycle a NOOP and every 7th a TURN, so that the last-action flag sees both."""

    name = "chaser"

    def reset(self, spec: SeatSpec | None = None, seed: int | None = None) -> None:
        self.spec, self.cycle = spec, 0

    def act(self, observation):
        self.cycle += 1
        if self.cycle % 9 == 0:
            return NOOP
        if self.cycle % 7 == 0:
            return Turn(30.0)
        ball = np.degrees(np.arctan2(observation[51], observation[52]))
        if observation[12] > 0 or (observation[53] > 0.97 and self.cycle % 2):  # kickable, or a KICK not sent
            return Kick(100.0, float(np.degrees(np.arctan2(observation[13], observation[14]))))
        return Dash(100.0, float(ball))


class Keeping(Policy):
    """A policy that keeps every state it is given, then lets ``inner`` decide."""

    def __init__(self, inner: Policy):
        self.inner = inner
        self.states: list[np.ndarray] = []
        self.actions: list[np.ndarray] = []
        self.trials: list[int] = []  #: the trial of each state
        self.trial = -1

    def reset(self, spec: SeatSpec, seed: int | None = None) -> None:
        self.trial += 1
        self.inner.reset(spec, seed=seed)

    def act(self, observation):
        action = self.inner.act(observation)
        self.trials.append(self.trial)
        self.states.append(np.array(observation, dtype=np.float64))
        self.actions.append(np.array(sanitize(action)[0], dtype=np.float64))
        return action


def touchline_game(offense: int = 1, defense: int = 1) -> HFOGame:
    """The deterministic, full-state game the recorded states are set into."""
    game = HFOGame(HFOConfig(offense=offense, defense=defense, deterministic=True, fullstate=True))
    game.reset(seed=0)
    return game


def set_show(game: HFOGame, ball: np.ndarray, players: np.ndarray) -> None:
    """Put ``game``'s world into one show (``ball`` row, ``players`` rows in seat order) and look."""
    world = game.world
    ball, players = np.asarray(ball, dtype=np.float64), np.asarray(players, dtype=np.float64)
    world.set_state(ball[0:2], ball[2:4], players[:, 0:2], players[:, 4], players[:, 2:4])
    world.stamina[:] = players[:, 6]
    game.perception.reset()
    game.perception.update(world)


def seat_vectors(game: HFOGame, ball: np.ndarray, players: np.ndarray, seat: int) -> np.ndarray:
    """Touchline's low-level vector of ``seat`` in every show."""
    out = []
    for t in range(len(ball)):
        set_show(game, ball[t], players[t])
        out.append(game.perception.low_level(game.world)[seat].copy())
    return np.stack(out)


def state_cycles(trials: list[int], episodes) -> np.ndarray:
    """The server cycle each state describes (-1: the run's first state, given at the connection,
    before any trial). In sync mode each ``getState()`` is one cycle: the run's first trial from its
    second cycle, every later trial from its third (HFO's API spends the first on NOOPs of its own),
    each to the cycle before its outcome."""
    trials = np.asarray(trials)
    cycles = np.empty(len(trials), dtype=np.int64)
    for trial in np.unique(trials):
        where = np.flatnonzero(trials == trial)
        if trial == 0:
            cycles[where[0]] = -1
            where = where[1:]
        first = episodes[trial].start + (1 if trial == 0 else 2)
        cycles[where] = first + np.arange(len(where))
    return cycles


def self_mismatch(show_vectors: np.ndarray, states: np.ndarray) -> np.ndarray:
    """Per state, the largest difference on the self features between HFO's vector and
    Touchline's for the show it was aligned to (about 0 under ``--fullstate``: the check of the
    alignment)."""
    return np.abs(show_vectors[:, SELF_INDICES] - states[:, SELF_INDICES]).max(axis=1)


def record(recording: Recording, hfo_dir: str | None) -> dict[str, np.ndarray]:
    r = recording
    config = HFOConfig(
        offense=r.offense,
        defense=r.defense,
        trials=r.trials,
        seed=r.seed,
        fullstate=r.fullstate,
        deterministic=r.fullstate,
    )

    def offense() -> Policy:
        return Chaser() if r.offense_policy == "chaser" else teachers.make(r.offense_policy)

    policies: list[Policy | None] = [Keeping(offense()) for _ in range(r.offense)]
    policies += [Keeping(teachers.make("goalie")) if r.goalie_agent else None] + [None] * (r.defense - 1)
    _, plans = options_for(config, policies)
    with tempfile.TemporaryDirectory() as scratch:
        run = run_trials_in_hfo(config, policies, hfo_dir=hfo_dir, log_dir=scratch, logging=True)
        log = parse_rcg(sorted(Path(scratch).glob("*.rcg"))[-1])
    tracks = [log.players[f"{plan.side}{plan.unum}"] for plan in plans]
    players = np.stack(
        [
            np.column_stack(
                [t.position, t.velocity, t.body, t.neck, t.stamina[:, 0], t.state.astype(float), t.view_width]
            )
            for t in tracks
        ],
        axis=1,
    )
    data = {
        # float32 keeps the log's 0.0001 m (and 0.001 degree) exactly enough: the files stay small
        "ball": log.ball.astype(np.float32),
        "players": players.astype(np.float32),
        "cycles": log.times.astype(np.int64),
        "playmodes": np.array([log.playmode_at(int(cycle)) for cycle in log.times]),
    }
    seats = {}
    for seat, policy in enumerate(policies):
        if policy is None:
            continue
        cycles = state_cycles(policy.trials, run.episodes)
        kept = np.flatnonzero(cycles >= 0)
        data[f"features_{seat}"] = np.stack(policy.states)[kept].astype(np.float32)  # HFO's C floats: exact
        data[f"rows_{seat}"] = np.array([log.index(int(cycles[k])) for k in kept], dtype=np.int64)
        data[f"actions_{seat}"] = np.stack(policy.actions)[kept].astype(np.float32)
        data[f"trials_{seat}"] = np.array(policy.trials, dtype=np.int64)[kept]
        seats[seat] = {"policy": policy.inner.name, "states": len(kept)}
    meta = {
        "options": f"{r.offense}v{r.defense}, {'--fullstate --deterministic' if r.fullstate else 'noise on'}, "
        f"offense agents {'Chaser' if r.offense_policy == 'chaser' else r.offense_policy}, "
        f"goalie {'teachers.Goalie as agent' if r.goalie_agent else 'agent2d npc'}, other defenders agent2d npcs",
        "recording": r.name,
        "seed": r.seed,
        "trials": r.trials,
        "seats": seats,
        "hfo_unums": [[plan.team, plan.unum] for plan in plans],
        "episodes": [(e.number, e.start, e.end, e.result) for e in run.episodes],
    }
    data["meta"] = np.array(json.dumps(meta))
    return data


def load(name: str) -> dict[str, np.ndarray]:
    """A committed recording, by name (see ``RECORDINGS``)."""
    with np.load(RECORDINGS[name].path) as data:
        return {key: data[key] for key in data.files}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--hfo-dir", default=None)
    parser.add_argument("--only", choices=sorted(RECORDINGS), action="append")
    args = parser.parse_args(argv)
    for name in args.only or sorted(RECORDINGS):
        recording = RECORDINGS[name]
        data = record(recording, args.hfo_dir)
        recording.path.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(recording.path, **data)
        seats = json.loads(str(data["meta"]))["seats"]
        print(f"{recording.path}: {len(data['ball'])} shows; seats {seats}")


if __name__ == "__main__":
    main()
