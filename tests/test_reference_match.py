"""The golden full matches recorded on the real rcssserver (tests/golden/matches/): what any real match
shows, which Touchline's full-match referee is compared against. The last test records a short match
on the real server and is skipped without it."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sim.reference.locate import hfo_available
from sim.reference.rcg import STATE_BITS, parse_rcg
from sim.reference.record_match import (
    COUNT_NAMES,
    PLAYMODE_NAMES,
    MatchOptions,
    build_golden,
    load_match,
    main,
    match_from_logs,
    play_match,
    summary,
)

MATCHES = sorted((Path(__file__).parent / "golden" / "matches").glob("match_*.npz"))
#: the modes in which rcssserver stops time (``Stadium::step``): the only ones whose shows repeat a cycle
STOPPED = {
    f"{mode}_{side}"
    for mode in ("goal", "offside", "foul_charge", "foul_push", "back_pass", "free_kick_fault", "catch_fault")
    for side in "lr"
}


def _other(side: str) -> str:
    return "r" if side == "l" else "l"


RAW = Path(__file__).parent / "golden" / "raw"


@pytest.fixture(scope="module", params=[p.name for p in MATCHES] + ["raw/match_short"])
def match(request):
    """Each committed match, and a short one built here from its committed raw logs (the conversion)."""
    if request.param.startswith("raw/"):
        return match_from_logs(RAW / "match_short.rcg.gz", RAW / "match_short.rcl.gz")
    return load_match(Path(__file__).parent / "golden" / "matches" / request.param)


def test_the_matches_are_committed_and_stay_small():
    assert len(MATCHES) >= 2
    sizes = {path.name: path.stat().st_size for path in MATCHES + sorted(RAW.glob("match_*"))}
    assert max(sizes.values()) < 3_200_000 and sum(sizes.values()) < 10_000_000, sizes


def test_the_arrays_have_one_row_per_show(match):
    rows = len(match.time)
    assert rows >= 2 * match.meta["options"]["half_time"] - 1, "a show a cycle, less the one at half time"
    assert match.ball.shape == (rows, 4) and match.ball.dtype == np.float32
    assert match.players.shape == (rows, 22, 5) and match.players.dtype == np.float32
    assert match.state.shape == (rows, 22) and match.counts.shape == (rows, 22, len(COUNT_NAMES))
    assert match.score.shape == (rows, 2) and match.playmode.shape == (rows,)
    assert match.playmode_names == list(PLAYMODE_NAMES) and match.count_names == list(COUNT_NAMES)
    assert match.meta["teams"] == ["base_left", "base_right"]
    assert int(match.meta["server_param"]["half_time"]) * 10 == match.meta["options"]["half_time"]


def test_the_match_starts_before_kick_off_and_ends_in_time_over(match):
    sequence = [mode for _, _, mode in match.mode_sequence()]
    assert sequence[0] == "before_kick_off" and sequence[1] in ("kick_off_l", "kick_off_r")
    assert match.modes[0] == sequence[1], "no show is logged before the kick-off"
    assert sequence[-1] == "time_over" and match.modes[-1] == "time_over"
    assert match.modes.count("time_over") == 1


def test_time_never_decreases_and_repeats_only_while_stopped(match):
    steps = np.diff(match.time)
    half = match.meta["options"]["half_time"]
    # the only gap: the step of cycle half_time ends in before_kick_off, which the game log never shows
    (gap,) = np.flatnonzero(steps != np.clip(steps, 0, 1))
    assert match.time[gap] == half - 1 and match.time[gap + 1] == half + 1
    assert set(np.unique(np.delete(steps, gap))) == {0, 1}
    modes = match.modes
    repeated = np.flatnonzero(steps == 0) + 1
    assert repeated.size > 0
    assert all(modes[row] in STOPPED for row in repeated)
    for cycle in np.unique(match.time[repeated]):
        rows = np.flatnonzero(match.time == cycle)
        stopped = {modes[row] for row in rows[1:]}
        assert len(stopped) == 1, "one stoppage per cycle"
        (mode,) = stopped
        if mode.startswith("goal_"):  # found by the step's referees, after the cycle's movement
            assert len(rows) == 51 and modes[rows[0]] == mode
        else:  # called at a command between steps: a tackle's foul, a catch's back pass, an offside kick
            assert len(rows) == 31 and modes[rows[0]] == "play_on"


def test_every_show_has_all_22_players_on(match):
    assert (match.state != 0).all()
    assert (match.state & STATE_BITS["stand"]).all(), "rcssserver sets STAND for every enabled player"
    goalies = (match.state & STATE_BITS["goalie"]) != 0
    assert goalies[:, [0, 11]].all() and not goalies[:, 1:11].any() and not goalies[:, 12:].any()


def test_the_shows_modes_follow_the_referees_sequence(match):
    shown = [match.modes[0]] + [b for a, b in zip(match.modes, match.modes[1:], strict=False) if a != b]
    sequence = iter(mode for _, _, mode in match.mode_sequence())
    assert all(mode in sequence for mode in shown), "each show's mode, in order, among the referee's calls"


def test_score_changes_only_at_goals(match):
    changed = np.flatnonzero((np.diff(match.score, axis=0) != 0).any(axis=1)) + 1
    for row in changed:
        gained = match.score[row] - match.score[row - 1]
        side = "l" if gained[0] else "r"
        assert sorted(gained.tolist()) == [0, 1]
        assert match.modes[row] == f"goal_{side}"
        assert match.modes[row - 1] != f"goal_{side}"
    goals = match.entries()["goal_l"] + match.entries()["goal_r"]
    assert len(changed) == goals == int(match.score[-1].sum())


def test_every_goal_is_followed_by_the_other_sides_kick_off(match):
    sequence = [mode for _, _, mode in match.mode_sequence()]
    for k, mode in enumerate(sequence):
        if mode.startswith("goal_") and mode.count("_") == 1:
            following = [m for m in sequence[k + 1 :] if m.startswith("kick_off_")]
            assert following and following[0] == f"kick_off_{_other(mode[-1])}"


def test_the_second_half_is_kicked_off_by_the_other_side(match):
    half = match.meta["options"]["half_time"]
    sequence = match.mode_sequence()
    first = sequence[1][2]
    breaks = [k for k, (cycle, _, mode) in enumerate(sequence) if mode == "before_kick_off" and cycle == half]
    assert len(breaks) == 1
    following = next(mode for _, _, mode in sequence[breaks[0] :] if mode.startswith("kick_off_"))
    assert following == f"kick_off_{_other(first[-1])}"
    # no show between the first half's last play (half_time - 1) and the second half's kick-off
    after = int(np.searchsorted(match.time, half + 1))
    assert match.time[after - 1] == half - 1 and match.modes[after] == following


def test_the_players_move_before_each_kick_off(match):
    assert match.move_player.size and (0 <= match.move_player).all() and (match.move_player < 22).all()
    # everyone moves into its own half before the match's first kick-off
    start = match.move_time[:, 0] == 0
    assert set(match.move_player[start].tolist()) == set(range(22))
    assert (match.move_xy[start, 0] <= 0).all(), "a move is in the mover's own half (its own x is negative)"


def test_a_missing_array_is_named(tmp_path):
    path = tmp_path / "bad.npz"
    np.savez_compressed(path, time=np.zeros(3))
    with pytest.raises(ValueError, match="missing playmode"):
        load_match(path)
    with pytest.raises(FileNotFoundError, match="no golden match file"):
        load_match(tmp_path / "none.npz")


def test_the_summary_prints_the_modes_and_the_score(capsys):
    main(["--summary", str(MATCHES[0])])
    out = capsys.readouterr().out
    match = load_match(MATCHES[0])
    assert f"{int(match.score[-1, 0])} - {int(match.score[-1, 1])}" in out
    assert "play_on" in out and out == summary(match) + "\n"


def test_bad_options_are_refused():
    with pytest.raises(ValueError, match="multiple of 10"):
        MatchOptions(half_time=105)
    with pytest.raises(SystemExit):
        main(["--half-time", "0", "--hfo-dir", "/nonexistent"])


@pytest.mark.hfo
@pytest.mark.skipif(not hfo_available(), reason="the real HFO is not here (set TOUCHLINE_HFO_DIR)")
def test_a_short_match_on_the_real_server_records_and_loads(tmp_path):
    from tests.test_reference_hfo import _processes_on

    options = MatchOptions(half_time=100, halves=2, seed=4)
    recorded = play_match(None, options, tmp_path / "logs", timeout=120)
    assert _processes_on(recorded.port) == [], "the server and the 22 players must all be gone"
    path = build_golden(recorded, tmp_path / "match.npz")
    match = load_match(path)
    assert match.mode_sequence()[0][2] == "before_kick_off" and match.modes[-1] == "time_over"
    assert int(match.time[-1]) == 200 and (match.state != 0).all()
    assert json.loads(json.dumps(match.meta))["options"]["half_time"] == 100
    log = parse_rcg(recorded.rcg)
    assert len(log.times) == len(match.time) and log.playmode_of_rows() == match.modes
