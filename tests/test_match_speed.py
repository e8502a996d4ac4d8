"""The fast match loop plays the same matches: three short seeded matches of the formation teams
(every variant), with the views built from perception and with ``fullstate``, give the commands,
play modes, calls, score and world state recorded in tests/golden/matches/formation_short.npz,
written by this module (``python -m tests.test_match_speed --write``). It was first written from the
code before the match loop, the views and the formation team were made faster (commit 2b3764b), and
the faster code played the same matches. It was written again for two deliberate changes of
behaviour: the teams' kick-off places follow ``PlayerView.kicks_off``, and ``formation-strong``
presses with two players and no more aims at the far post or leads its passes. Run with ``--write``
only to record such a change."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pytest

from sim.match import MatchRules
from sim.match_game import MatchGame, Move, _safe
from teachers.teams import make_team

GOLDEN = Path(__file__).parent / "golden" / "matches" / "formation_short.npz"
RULES = MatchRules(half_time=500, nr_extra_halfs=0)
#: the cases: whether the players know the state exactly, the teams (every variant plays) and the seed;
#: between them goals for either side, a drop ball, a goalie's catch and its free kick
CASES = {
    "views": (False, "formation", "formation", 9),
    "views_variants": (False, "formation", "formation-strong", 5),
    "fullstate": (True, "formation-weak", "formation", 0),
}
MOVE = -1.0  #: the command type a ``Move`` is recorded with: (-1, x, y)


def _as_row(command) -> tuple[float, float, float]:
    if isinstance(command, Move):
        return (MOVE, command.x, command.y)
    kind, power, direction = command
    return (float(kind), float(power), float(direction))


def play(fullstate: bool, left_team: str, right_team: str, seed: int) -> dict[str, np.ndarray]:
    """The short match, every cycle's commands and play mode and ball, and its end."""
    game = MatchGame(rules=RULES, seed=seed, fullstate=fullstate)
    left, right = make_team(left_team), make_team(right_team)
    left.reset(1, 11, seed)
    right.reset(-1, 11, seed + 1)
    commands, modes, balls = [], [], []
    while not game.match.over:
        given = _safe(left, game.views(1)), _safe(right, game.views(-1))
        commands.append([_as_row(c) for c in given[0]] + [_as_row(c) for c in given[1]])
        game.step(*given)
        modes.append(int(game.match.mode))
        balls.append(game.match.ball.copy())
    match, world = game.match, game.match.world
    calls = np.array([(c.time, c.stoppage, int(c.mode), c.ball[0], c.ball[1]) for c in match.calls])
    return {
        "commands": np.array(commands),
        "modes": np.array(modes, dtype=np.int64),
        "ball": np.array(balls),
        "calls": calls,
        "score": np.array(match.score, dtype=np.int64),
        "invalid": np.array(game.invalid, dtype=np.int64),
        "position": world.position.copy(),
        "velocity": world.velocity.copy(),
        "body_angle": world.body_angle.copy(),
        "stamina": world.stamina.copy(),
        "ball_catcher": np.array(-1 if match.ball_catcher is None else match.ball_catcher),
    }


def _load() -> dict[str, dict[str, np.ndarray]]:
    with np.load(GOLDEN) as data:
        out: dict[str, dict[str, np.ndarray]] = {case: {} for case in CASES}
        for key in data.files:
            case, name = key.split("/", 1)
            out[case][name] = data[key]
    return out


def _rounding_divergence(got: dict, expected: dict) -> int | None:
    """The cycle from which the two matches may part by rounding alone, or None if they never differ.

    A machine whose maths library rounds a sine or an arctangent one unit differently (numpy picks
    its routines by the CPU's instruction set) plays the same match only until that last-place
    difference has grown: the play is chaotic, and it grows past 1e-9 in a few hundred cycles. A
    change of the rules or of a team differs by far more at its first cycle. So the first cycle
    that differs must differ by less than 1e-12; the match is compared exactly up to the cycle where
    the difference reaches 1e-9."""
    cycles = min(len(got["ball"]), len(expected["ball"]))
    ball = np.abs(got["ball"][:cycles] - expected["ball"][:cycles]).max(axis=1)
    commands = np.abs(got["commands"][:cycles] - expected["commands"][:cycles]).reshape(cycles, -1).max(axis=1)
    difference = np.maximum(ball, commands)
    if not difference.any():
        assert len(got["ball"]) == len(expected["ball"]), "the match lasted another number of cycles"
        return None
    first = int(np.argmax(difference > 0))
    assert difference[first] < 1e-12, f"cycle {first} differs by {difference[first]:.3g}: a change of play"
    grown = difference >= 1e-9
    return int(np.argmax(grown)) if grown.any() else cycles


@pytest.mark.parametrize("case", list(CASES))
def test_a_seeded_match_plays_as_recorded(case):
    expected = _load()[case]
    got = play(*CASES[case])
    parted = _rounding_divergence(got, expected)
    if parted is not None:  # the same match up to where rounding alone parted them
        assert parted >= 100, f"rounding parted the matches at cycle {parted}"
        np.testing.assert_array_equal(got["modes"][:parted], expected["modes"][:parted], err_msg="modes")
        return
    assert got["commands"].shape == expected["commands"].shape, "the match lasted another number of cycles"
    for name in ("modes", "score", "invalid", "ball_catcher"):
        np.testing.assert_array_equal(got[name], expected[name], err_msg=name)
    np.testing.assert_array_equal(got["calls"][:, :3], expected["calls"][:, :3], err_msg="calls")
    for name in ("commands", "ball", "calls", "position", "velocity", "body_angle", "stamina"):
        np.testing.assert_allclose(got[name], expected[name], rtol=0, atol=1e-9, err_msg=name)


def test_the_recorded_matches_have_goals_and_set_plays():
    for expected in _load().values():
        modes = set(expected["calls"][:, 2].astype(int).tolist())
        assert len(modes) >= 6 and expected["commands"].shape[0] > 2 * RULES.half_time
        assert (expected["commands"][:, :, 0] == MOVE).any()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--write", action="store_true", help="record the golden file from the code as it is")
    args = parser.parse_args()
    if not args.write:
        parser.error("nothing to do without --write (the test is run by pytest)")
    arrays = {f"{case}/{name}": value for case, how in CASES.items() for name, value in play(*how).items()}
    GOLDEN.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(GOLDEN, **arrays)
    print(f"{GOLDEN}: {GOLDEN.stat().st_size} bytes")


if __name__ == "__main__":
    main()
