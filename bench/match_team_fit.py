"""How closely learned teams (agents.match_team checkpoints) follow their teacher, in two places:

- on the teacher's own held-out cycles (a formation v formation match not trained on): the share
  of command types matched, and the recall of dashes and turns;
- on the learner's own states (it plays a match against the teacher; every cycle the teacher is
  asked what it would command in the same view): the share of types matched. This is the gap that
  DAgger closes, and the one that decides a match.

    python bench/match_team_fit.py runs/teams/mlp_roles.pt runs/teams/lstm_roles.pt [--half-time 1000]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agents import match_team  # noqa: E402
from sim.actions import ActionType  # noqa: E402

SEATS = range(match_team.SEATS)


def held_out(team: match_team.LearnedTeam, data) -> np.ndarray:
    """The confusion of command types (rows the teacher's, columns the team's) on recorded cycles;
    an LSTM runs each recorded sequence from a zero state, as it plays after a kick-off."""
    confusion = np.zeros((len(ActionType), len(ActionType)), dtype=int)
    for seat in SEATS:
        network = team.networks[team.group_of[seat]]
        for observations, commands in data[seat]:
            inputs = torch.from_numpy(match_team.features(observations, [seat] * len(observations)))
            with torch.no_grad():
                outputs, _ = network(inputs[None] if team.model == "lstm" else inputs)
            outputs = outputs[0] if team.model == "lstm" else outputs
            predicted = team.encoding.decode(outputs.numpy())[:, 0].astype(int)
            np.add.at(confusion, (commands[:, 0].astype(int), predicted), 1)
    return confusion


def on_own_states(path: str, half_time: int, seed: int) -> np.ndarray:
    """The confusion on the learner's own states: it plays the left side against the teacher, and
    the teacher is asked for the same views."""
    from sim.actions import sanitize
    from sim.match import LEFT, RIGHT, MatchRules
    from sim.match_game import MatchGame, Move, _safe
    from teachers.teams import make_team

    team, teacher, other = match_team.LearnedTeam(path), make_team("formation"), make_team("formation")
    game = MatchGame(rules=MatchRules(half_time=half_time, nr_extra_halfs=0), seed=seed)
    team.reset(LEFT, 11, seed)
    teacher.reset(LEFT, 11, seed)
    other.reset(RIGHT, 11, seed + 1)
    confusion = np.zeros((len(ActionType), len(ActionType)), dtype=int)
    while not game.match.over:
        views = game.views(LEFT)
        played, asked = _safe(team, views), _safe(teacher, views)
        if game.match.mode not in match_team._PLACING:
            for mine, wanted in zip(played, asked, strict=True):
                if isinstance(mine, Move | Exception) or isinstance(wanted, Move | Exception):
                    continue
                confusion[int(sanitize(wanted)[0][0]), int(sanitize(mine)[0][0])] += 1
        game.step(played, _safe(other, game.views(RIGHT)))
    return confusion


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("checkpoints", nargs="+")
    parser.add_argument("--half-time", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=77)
    args = parser.parse_args()
    torch.set_num_threads(1)
    data = match_team.record("formation", 1, args.half_time, args.seed)
    print(f"held-out: one formation v formation match, 2 x {args.half_time} cycles, seed {args.seed}")
    print("| checkpoint | held-out types matched | dash recall | turn recall | own states: types matched |")
    print("|---|---|---|---|---|")
    for path in args.checkpoints:
        team = match_team.LearnedTeam(path)
        confusion = held_out(team, data)
        own = on_own_states(path, args.half_time, args.seed + 1)
        dash, turn = ActionType.DASH, ActionType.TURN
        print(
            f"| {Path(path).stem} | {np.trace(confusion) / confusion.sum():.1%} "
            f"| {confusion[dash, dash] / confusion[dash].sum():.1%} "
            f"| {confusion[turn, turn] / confusion[turn].sum():.1%} "
            f"| {np.trace(own) / own.sum():.1%} |",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
