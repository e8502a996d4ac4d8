"""Record HFO's low-level feature vectors with the server's state they were computed from.

A short 1v1 run in the real HFO (``--fullstate --deterministic``): ``Chaser`` (below) plays the
offense agent seat, HFO's agent2d goalie npc the defense. Every state the agent's ``getState()``
gave is kept with the game log's show (``sim.reference.rcg``) of the cycle it describes, so that a
test can put Touchline's world into that state and compare its own vector index by index
(``tests/test_fidelity_features.py``). Regenerate with::

    python -m sim.reference.record_features --hfo-dir DIR [--trials 6] [--out tests/golden/features/lowlevel_1v1.npz]

Alignment: a state names no cycle, so each one is matched to the first run of following shows whose
self features (position and body: the landmark and edge indices 13..49) Touchline reproduces within
1e-4, and of those (an agent standing still during the API's NOOPs after a trial matches several)
to the one closest on the ball's and the opponent's positions; a state without a match is left out
(the count is in ``meta``). The file holds ``features`` (HFO's vectors), ``shows`` (per state: ball
x, y, vx, vy; offense x, y; goalie x, y; offense vx, vy; goalie vx, vy; both bodies; both staminas;
both state bits), ``cycles``, ``trials``, ``playmodes``, ``actions`` (what the agent chose in the
state) and ``meta`` (the options and the server's trial log). docs/FIDELITY.md, Features.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np

from sim.actions import NOOP, Dash, Kick, Turn, sanitize
from sim.hfo import HFOConfig, HFOGame
from sim.policy import Policy, SeatSpec
from sim.reference.driver import run_trials_in_hfo
from sim.reference.rcg import parse_rcg

DEFAULT_OUT = Path("tests/golden/features/lowlevel_1v1.npz")
#: the indices that depend on the agent's own position and body only (landmarks, edges)
SELF_INDICES = slice(13, 50)
#: the other indices of positions (the ball's and the opponent's angle and proximity)
POSITION_INDICES = np.array([51, 52, 53, 58, 59, 60])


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


class Recording(Policy):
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


def touchline_game():
    """The deterministic, full-state 1v1 game the recorded states are set into."""
    game = HFOGame(HFOConfig(offense=1, defense=1, deterministic=True, fullstate=True))
    game.reset(seed=0)
    return game


def set_show(game: HFOGame, row: np.ndarray) -> None:
    """Put ``game``'s world into the state of one row of ``shows`` (see ``record``) and look."""
    world = game.world
    world.set_state(row[0:2], row[2:4], row[4:8].reshape(2, 2), row[12:14], row[8:12].reshape(2, 2))
    world.stamina[:] = row[14:16]
    game.perception.reset()
    game.perception.update(world)


def record(hfo_dir: str | None, trials: int, seed: int) -> dict[str, np.ndarray]:
    config = HFOConfig(offense=1, defense=1, trials=trials, seed=seed, fullstate=True, deterministic=True)
    agent = Recording(Chaser())
    with tempfile.TemporaryDirectory() as scratch:
        run = run_trials_in_hfo(config, [agent, None], hfo_dir=hfo_dir, log_dir=scratch, logging=True)
        log = parse_rcg(sorted(Path(scratch).glob("*.rcg"))[-1])
    offense, goalie = log.players["l11"], log.players["r1"]
    shows = np.stack(
        [
            np.concatenate(
                [
                    log.ball[t],
                    offense.position[t],
                    goalie.position[t],
                    offense.velocity[t],
                    goalie.velocity[t],
                    [offense.body[t], goalie.body[t], offense.stamina[t, 0], goalie.stamina[t, 0]],
                    [offense.state[t], goalie.state[t]],
                ]
            )
            for t in range(len(log.times))
        ]
    )
    game = touchline_game()
    show_vectors = []
    for row in shows:
        set_show(game, row)
        show_vectors.append(game.perception.low_level(game.world)[0])
    show_vectors = np.stack(show_vectors)
    kept_states, kept_rows, kept_actions, kept_trials = [], [], [], []
    cursor = 0
    for state, action, trial in zip(agent.states, agent.actions, agent.trials, strict=True):
        errors = np.abs(show_vectors[cursor:, SELF_INDICES] - state[SELF_INDICES]).max(axis=1)
        matches = np.flatnonzero(errors < 1e-4)
        if len(matches) == 0:
            continue
        # an agent standing still matches several shows (the API's NOOPs after a trial's end):
        # of the first run of matching shows, the one that agrees best on every other position index
        gaps = np.flatnonzero(np.diff(matches) > 1)
        first_run = matches[: gaps[0] + 1] if len(gaps) else matches
        rest = np.abs(show_vectors[cursor + first_run][:, POSITION_INDICES] - state[POSITION_INDICES]).max(axis=1)
        cursor += int(first_run[int(np.argmin(rest))])
        kept_states.append(state)
        kept_rows.append(cursor)
        kept_actions.append(action)
        kept_trials.append(trial)
    rows = np.array(kept_rows, dtype=np.int64)
    meta = {
        "options": "1v1, --fullstate --deterministic, "
        "offense agent (sim.reference.record_features.Chaser), agent2d goalie npc",
        "seed": seed,
        "trials": trials,
        "episodes": [(e.number, e.start, e.end, e.result) for e in run.episodes],
        "states_seen": len(agent.states),
    }
    return {
        "features": np.stack(kept_states).astype(np.float32),  # HFO's features are C floats: exact
        "cycles": log.times[rows].astype(np.int64),
        "shows": shows[rows],
        "actions": np.stack(kept_actions),
        "trials": np.array(kept_trials, dtype=np.int64),
        "playmodes": np.array([log.playmode_at(int(log.times[row])) for row in rows]),
        "meta": np.array(json.dumps(meta)),
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--hfo-dir", default=None)
    parser.add_argument("--trials", type=int, default=6)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = parser.parse_args(argv)
    data = record(args.hfo_dir, args.trials, args.seed)
    np.savez_compressed(args.out, **data)
    print(f"{args.out}: {len(data['features'])} states of {json.loads(str(data['meta']))['states_seen']}")


if __name__ == "__main__":
    main()
