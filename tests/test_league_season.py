"""League seasons of full matches (league.season, ``touchline league``): the schedule, the table,
a real SQLite store that survives a kill, ratings, bad files."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from league import season as seasons
from league.stats import match_ratings
from sim.params import ConfigError

ROOT = Path(__file__).resolve().parents[1]


def season_file(tmp_path: Path, teams=("formation", "formation-weak", "chasers"), legs=1, half_time=40, **extra):
    lines = [
        "[season]",
        'name = "test"',
        "seed = 3",
        f"teams = {json.dumps(list(teams))}",
        f"legs = {legs}",
        'store = "test.sqlite"',
        "workers = 1",
        *[f"{key} = {json.dumps(value)}" for key, value in extra.items()],
        "[match]",
        f"half_time = {half_time}",
        "kick_off_wait = 5",
    ]
    path = tmp_path / "season.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_every_pair_meets_home_and_away_and_nobody_plays_twice_a_round():
    teams = ["a", "b", "c", "d", "e"]
    fixtures = seasons.schedule(teams, 2, seed=1)
    pairs = [(home, away) for _, home, away, _ in fixtures]
    assert len(pairs) == 20 and len(set(pairs)) == 20  # each ordered pair once: home and away
    first_leg = pairs[:10]
    assert {frozenset(p) for p in first_leg} == {frozenset((x, y)) for x in teams for y in teams if x < y}
    for start in range(0, 10, 2):  # five teams: rounds of two matches, one team resting
        playing = [t for pair in first_leg[start : start + 2] for t in pair]
        assert len(playing) == len(set(playing))
    assert len({seed for *_, seed in fixtures}) == 20


def test_the_table_gives_three_points_a_win_one_a_draw_and_orders_by_points_then_goals():
    rows = [
        {"home": "a", "away": "b", "home_goals": 2, "away_goals": 0, "status": "DONE"},
        {"home": "b", "away": "c", "home_goals": 1, "away_goals": 1, "status": "DONE"},
        {"home": "c", "away": "a", "home_goals": 3, "away_goals": 0, "status": "DONE"},
        {"home": "a", "away": "c", "home_goals": 0, "away_goals": 0, "status": "ERROR"},
    ]
    table = {e["team"]: e for e in seasons.table(rows)}
    assert [e["team"] for e in seasons.table(rows)] == ["c", "a", "b"]
    assert (table["c"]["P"], table["c"]["W"], table["c"]["D"], table["c"]["Pts"], table["c"]["GD"]) == (2, 1, 1, 4, 3)
    assert (table["a"]["Pts"], table["a"]["GF"], table["a"]["GA"]) == (3, 2, 3)
    assert (table["b"]["Pts"], table["b"]["L"]) == (1, 1)


def test_ratings_put_the_team_that_wins_everything_first_with_intervals():
    matches = [("strong", "weak", 3, 0), ("weak", "strong", 0, 2), ("strong", "mid", 1, 0), ("mid", "weak", 2, 2)]
    ratings = match_ratings(matches * 3, samples=50)
    assert ratings["strong"]["rating"] > ratings["mid"]["rating"] > ratings["weak"]["rating"]
    for r in ratings.values():
        assert r["low"] <= r["rating"] <= r["high"]


def test_a_season_killed_midway_resumes_to_the_same_table(tmp_path):
    path = season_file(tmp_path)
    season = seasons.load(path)

    class Killed(Exception):
        pass

    def kill_after_first(row, result):
        raise Killed

    with pytest.raises(Killed):
        seasons.run_season(season, progress=kill_after_first)
    rows, _ = seasons.results(season.store, "test")
    assert [r["status"] for r in rows].count("DONE") == 1  # the match that ended is stored
    with pytest.raises(ConfigError, match="--resume"):
        seasons.run_season(season)  # a second start must not overwrite it
    summary = seasons.run_season(season, resume=True)
    assert summary.played == 2 and summary.total == 3
    resumed = seasons.table(seasons.results(season.store, "test")[0])

    again = tmp_path / "again"
    again.mkdir()
    fresh = seasons.load(season_file(again))
    seasons.run_season(fresh)
    assert seasons.table(seasons.results(fresh.store, "test")[0]) == resumed


def test_a_season_keeps_each_match_as_a_log_that_replays_bit_for_bit(tmp_path):
    from sim import match_log

    season = seasons.load(season_file(tmp_path, teams=("formation", "chasers"), match_logs=True))
    seasons.run_season(season)
    rows, _ = seasons.results(season.store, "test")
    log = match_log.read(season.log_dir / rows[0]["match_log"])
    assert log.score == (rows[0]["home_goals"], rows[0]["away_goals"])
    assert match_log.check(log) == []  # re-simulated from its commands: the same match


def test_bad_season_files_are_refused_with_the_reason(tmp_path):
    with pytest.raises(ConfigError, match="unknown.*nope"):
        seasons.load(season_file(tmp_path, teams=("formation", "nope")))
    with pytest.raises(ConfigError, match="at least two"):
        seasons.load(season_file(tmp_path, teams=("formation",)))
    with pytest.raises(ConfigError, match="legs"):
        seasons.load(season_file(tmp_path, legs=3))
    with pytest.raises(ConfigError, match="half_time"):
        seasons.load(season_file(tmp_path, half_time=0))
    season = seasons.load(season_file(tmp_path))
    seasons.run_season(season)
    changed = seasons.load(season_file(tmp_path, half_time=41))
    with pytest.raises(ConfigError, match="other settings"):
        seasons.run_season(changed, resume=True)
    season.store.write_bytes(b"not a database at all, not at all" * 100)
    with pytest.raises(ConfigError, match="not a Touchline season store"):
        seasons.results(season.store)


def test_the_league_command_prints_the_table_and_writes_the_report(tmp_path):
    path = season_file(tmp_path, teams=("formation", "chasers"), legs=2)
    result = subprocess.run(
        [sys.executable, "-m", "league.cli", "league", str(path), "--json", "--no-progress"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert [e["P"] for e in data["table"]] == [2, 2]
    assert sum(e["Pts"] for e in data["table"]) in (4, 5, 6)  # two matches: 3 points or 2 for a draw each
    report = Path(data["report"])
    assert report.exists() and report.with_suffix(".png").exists()
    bad = subprocess.run(
        [sys.executable, "-m", "league.cli", "league", str(tmp_path / "missing.toml")],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert bad.returncode != 0 and "no such file" in bad.stderr and "Traceback" not in bad.stderr
