"""The replay viewer: what a .rrd written by ``touchline replay`` (and by a live session) holds, read
back from the file: every blueprint view shows logged entities, the colours are ``sim.render``'s,
players are numbered discs with kickable areas and stamina bars, a scoreboard and a match panel
give the trial, cycle and outcome, the chosen-action plot holds the executed commands; and
``replay --check`` verifies without opening a viewer and fails when it cannot."""

from __future__ import annotations

import os
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest

import teachers
from sim import matchlog, render
from sim.hfo import HFOConfig, run_trials
from sim.params import ServerParams
from sim.trial import CycleRecords

RERUN = str(Path(sys.executable).parent / "rerun")
TOUCHLINE = [sys.executable, "-m", "league.cli"]
SEATS = ["offense", "offense", "goalie", "defender"]
#: the archetype components each kind of view draws
VIEW_DATA = {
    "2D": ("Points2D:", "LineStrips2D:", "Ellipses2D:"),
    "TimeSeries": ("Scalars:scalars",),
    "TextLog": ("TextLog:text",),
    "TextDocument": ("TextDocument:text",),
}


def packed(colour) -> int:
    r, g, b, *a = colour
    return (r << 24) | (g << 16) | (b << 8) | (a[0] if a else 255)


def read_rrd(path: Path) -> tuple[list[dict], dict[str, dict[str, list]], dict[str, dict[str, list]]]:
    """(views, static, temporal) of a recording file: each view's class, name, origin and queries
    (from the blueprint stored in the file), and per entity path its components' values."""
    from rerun.chunk import RrdReader

    reader = RrdReader(path)
    (blueprint,) = reader.blueprints()
    (recording,) = reader.recordings()
    parts: dict[str, dict[str, list]] = defaultdict(dict)
    for chunk in reader.stream(store=blueprint):
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            if ":" in name:
                parts[str(chunk.entity_path)][name] = batch.column(name).to_pylist()
    views = [
        {
            "class": fields["ViewBlueprint:class_identifier"][0][0],
            "name": fields["ViewBlueprint:display_name"][0][0],
            "origin": "/" + fields["ViewBlueprint:space_origin"][0][0].strip("/"),
            "queries": parts[f"{path}/ViewContents"]["ViewContents:query"][0],
        }
        for path, fields in parts.items()
        if "ViewBlueprint:class_identifier" in fields
    ]
    static: dict[str, dict[str, list]] = defaultdict(dict)
    temporal: dict[str, dict[str, list]] = defaultdict(lambda: defaultdict(list))
    for chunk in reader.stream(store=recording):
        entity = str(chunk.entity_path)
        if entity.startswith("/__properties"):
            continue
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            if ":" in name:
                values = batch.column(name).to_pylist()
                if chunk.is_static:
                    static[entity][name] = values
                else:
                    temporal[entity][name].extend(values)
    return views, static, temporal


def matches(queries: list[str], origin: str, entity: str) -> bool:
    """Rerun's entity path filter: ``+``/``-`` rules, exact paths or ``/**`` subtrees, the most
    specific matching rule wins (docs of ``rerun.blueprint.archetypes.ViewContents``)."""
    best = None
    for order, query in enumerate(queries):
        query = query.strip()
        include = not query.startswith("-")
        path = query.lstrip("+-").strip().replace("$origin", origin)
        path = "/" + path.strip("/")
        recursive = path.endswith("/**")
        assert "*" not in (path[:-3] if recursive else path), f"unsupported query {query!r} (only a /** suffix)"
        root = path[:-3] or "/" if recursive else path
        if recursive:
            hit = entity == root or entity.startswith(root.rstrip("/") + "/")
        else:
            hit = entity == root
        if hit:
            key = (len(root), not recursive, order)
            if best is None or key > best[0]:
                best = (key, include)
    return best is not None and best[1]


def assert_views_show_logged_entities(path: Path) -> tuple[list[dict], dict, dict]:
    views, static, temporal = read_rrd(path)
    assert {view["class"] for view in views} == set(VIEW_DATA)
    entities = set(static) | set(temporal)
    shown = set()
    for view in views:
        contents = {e for e in entities if matches(view["queries"], view["origin"], e)}
        assert any(temporal.get(e) for e in contents), f"view {view['name']!r} shows no data ({view['queries']})"
        for entity in contents:
            components = {*static.get(entity, {}), *temporal.get(entity, {})}
            assert any(c.startswith(VIEW_DATA[view["class"]]) for c in components), (view["name"], entity)
        shown |= contents
    assert shown == entities, f"logged but in no view: {entities - shown}"
    return views, static, temporal


@pytest.fixture(scope="module")
def match_log(tmp_path_factory):
    folder = tmp_path_factory.mktemp("viewer")
    config = HFOConfig(offense=2, defense=2, trials=1, seed=3)
    logs = matchlog.play_trials(config, [teachers.make(name) for name in SEATS], range(1))
    return matchlog.write(folder / "log.npz", config, ServerParams(), SEATS, logs)


def test_replay_draws_a_match_viewer(match_log, tmp_path):
    out = tmp_path / "trial.rrd"
    result = subprocess.run(
        [*TOUCHLINE, "replay", f"{match_log}#0", "--save", str(out)], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    verify = subprocess.run([RERUN, "rrd", "verify", str(out)], capture_output=True, text=True, timeout=60)
    assert verify.returncode == 0, verify.stdout + verify.stderr
    views, static, temporal = assert_views_show_logged_entities(out)

    stored = matchlog.MatchLog(match_log).trial(0)
    params, arrays, cycles = stored.params, stored.arrays, stored.info["cycles"]
    pitch = next(view for view in views if view["class"] == "2D")
    assert pitch["origin"] == "/pitch"
    # a green pitch with white lines, the players in render()'s colours, numbered
    assert background_colour(out) == packed(render.GRASS)
    assert static["/pitch/lines"]["LineStrips2D:colors"][0] == [packed(render.LINE)]
    expected = [render.OFFENSE, render.OFFENSE, render.GOALIE, render.DEFENSE]
    assert static["/pitch/players"]["Points2D:colors"][0] == [packed(c) for c in expected]
    assert static["/pitch/players"]["Points2D:labels"][0] == ["1", "2", "1", "2"]
    assert len(temporal["/pitch/players"]["Points2D:positions"]) == cycles + 1
    # kickable areas around the players, of the referee's radius
    kickable = params.player_size + params.ball_size + params.kickable_margin
    assert np.allclose(static["/pitch/kickable"]["Ellipses2D:half_sizes"][0], kickable)
    assert np.allclose(temporal["/pitch/kickable"]["Ellipses2D:centers"][-1], arrays["players"][-1, :, :2])
    # stamina bars: 2 m full, the level as long as the stamina's share
    level = np.array(temporal["/pitch/stamina/level"]["LineStrips2D:strips"][-1])
    assert level[:, 1, 0] - level[:, 0, 0] == pytest.approx(2.0 * arrays["stamina"][-1] / params.stamina_max, abs=1e-4)
    # the scoreboard and the match panel give the cycle and the outcome
    boards = [labels[0] for labels in temporal["/pitch/scoreboard"]["Points2D:labels"]]
    assert len(boards) == cycles + 1 and "cycle 0 " in boards[0] and "in play" in boards[0]
    assert f"cycle {cycles} " in boards[-1] and stored.info["outcome"] in boards[-1]
    documents = [d[0] for d in temporal["/match"]["TextDocument:text"]]
    assert "in play" in documents[0] and stored.info["outcome"] in documents[-1]
    assert f"after {cycles} cycles" in documents[-1]
    assert "`offense`" in documents[0] and "`defender`" in documents[0]
    # the chosen-action plot holds each player's executed command types
    chosen = next(view for view in views if view["name"].startswith("Chosen action"))
    assert "0 DASH" in chosen["name"]
    for seat, label in enumerate(["O1", "O2", "G1", "D2"]):
        types = [v[0] for v in temporal[f"/action/type/{label}"]["Scalars:scalars"]]
        assert types == arrays["actions"][:, seat, 0].tolist()
        assert matches(chosen["queries"], chosen["origin"], f"/action/type/{label}")


def background_colour(path: Path) -> int:
    """The pitch view's background colour, from the blueprint stored in the file."""
    from rerun.chunk import RrdReader

    reader = RrdReader(path)
    (colour,) = [
        chunk.to_record_batch().column("Background:color").to_pylist()[0][0]
        for chunk in reader.stream(store=reader.blueprints()[0])
        if str(chunk.entity_path).endswith("/Background")
    ]
    return colour


def test_a_live_recording_has_the_replay_views(tmp_path):
    from league.live import LiveStream

    config = HFOConfig(trials=2, seed=4)
    out = tmp_path / "live.rrd"
    live = LiveStream(config, ServerParams(), ["teacher", "goalie"], save=out)
    records = run_trials(config, [teachers.make("teacher"), teachers.make("goalie")], observers=[CycleRecords(live)])
    live.close()
    _, _, temporal = assert_views_show_logged_entities(out)
    boards = [labels[0] for labels in temporal["/pitch/scoreboard"]["Points2D:labels"]]
    goals = sum(r.outcome.name == "GOAL" for r in records)
    assert boards[-1].endswith(f"goals {goals} of 2") and records[-1].outcome.name in boards[-1]
    final = temporal["/match"]["TextDocument:text"][-1][0]
    assert all(f"| {r.outcome.name} |" in final for r in records)


def test_the_old_wildcard_query_is_caught():
    with pytest.raises(AssertionError, match="unsupported query"):
        matches(["action/*/type"], "/action", "/action/O1/type")
    assert matches(["$origin/**"], "/action/type", "/action/type/O1")
    assert not matches(["$origin/**", "- $origin/O1"], "/action/type", "/action/type/O1")


def test_replay_check_opens_no_viewer_and_fails_when_it_cannot_verify(match_log, tmp_path):
    env = {**os.environ, "TMPDIR": str(tmp_path / "tmp")}
    (tmp_path / "tmp").mkdir()
    good = subprocess.run(
        [*TOUCHLINE, "replay", str(match_log), "--check"], capture_output=True, text=True, timeout=120, env=env
    )
    assert good.returncode == 0, good.stderr
    assert good.stdout.count("re-simulates bit for bit") == 1
    assert ".rrd" not in good.stderr and not list((tmp_path / "tmp").iterdir())  # nothing written for a viewer

    config = HFOConfig(trials=2, seed=8)
    policies = [teachers.make("teacher"), teachers.make("goalie")]
    bent = matchlog.play_trials(config, policies, range(2))
    bent[1].state_digest = "0" * 64
    outcomes_only = matchlog.play_trials(config, policies, range(2), keep_arrays=False)
    for name, logs, message in (
        ("bent", bent, "state digest differs"),
        ("outcomes", outcomes_only, "cannot verify: its match log holds the outcome only"),
    ):
        path = matchlog.write(tmp_path / f"{name}.npz", config, ServerParams(), ["teacher", "goalie"], logs)
        result = subprocess.run(
            [*TOUCHLINE, "replay", str(path), "--check"], capture_output=True, text=True, timeout=120, env=env
        )
        assert result.returncode == 1, result.stdout + result.stderr
        assert message in result.stdout
        assert "trials failed the check" in result.stderr and "Traceback" not in result.stderr
    assert not list((tmp_path / "tmp").iterdir())


@pytest.fixture(scope="module")
def full_match(tmp_path_factory):
    from sim import match_log
    from sim.match import MatchRules
    from teachers.teams import make_team

    rules = MatchRules(half_time=60, nr_extra_halfs=0)
    _, log = match_log.play_logged_match(make_team("formation"), make_team("formation-weak"), rules=rules, seed=5)
    return match_log.write(tmp_path_factory.mktemp("full") / "match.npz", log)


def test_a_full_match_replay_draws_both_teams_score_clock_and_calls(full_match, tmp_path):
    from league.match_replay import scoreboard_texts
    from sim import match_log

    out = tmp_path / "match.rrd"
    result = subprocess.run(
        [*TOUCHLINE, "replay", str(full_match), "--save", str(out), "--check"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "match: re-simulates bit for bit" in result.stdout
    verify = subprocess.run([RERUN, "rrd", "verify", str(out)], capture_output=True, text=True, timeout=60)
    assert verify.returncode == 0, verify.stdout + verify.stderr
    views, static, temporal = assert_views_show_logged_entities(out)

    log = match_log.read(full_match)
    arrays, rows = log.arrays, log.cycles + 1
    pitch = next(view for view in views if view["class"] == "2D")
    assert pitch["origin"] == "/pitch" and background_colour(out) == packed(render.GRASS)
    # the whole pitch: both goal lines, penalty areas (fronts at 36 m) and goal areas (47 m), both goals
    xs = {float(x) for strip in static["/pitch/lines"]["LineStrips2D:strips"][0] for x in np.round(strip, 1)[:, 0]}
    assert {-52.5, -47.0, -36.0, 0.0, 36.0, 47.0, 52.5} <= xs
    assert len(static["/pitch/goals"]["LineStrips2D:strips"][0]) == 2
    # both teams in their colours, goalies marked, numbered 1..11 each
    colours = static["/pitch/players"]["Points2D:colors"][0]
    assert colours == [packed(render.side_colour(1, k == 0)) for k in range(11)] + [
        packed(render.side_colour(-1, k == 0)) for k in range(11)
    ]
    assert len(set(colours)) == 4
    assert static["/pitch/players"]["Points2D:labels"][0] == [str(k) for k in range(1, 12)] * 2
    positions = temporal["/pitch/players"]["Points2D:positions"]
    assert len(positions) == rows and np.allclose(positions[-1], arrays["players"][-1, :, :2])
    level = np.array(temporal["/pitch/stamina/level"]["LineStrips2D:strips"][-1])
    assert level[:, 1, 0] - level[:, 0, 0] == pytest.approx(2.0 * arrays["stamina"][-1] / 8000.0, abs=1e-4)
    # the scoreboard: teams, score, half, clock with stoppage, play mode, every row
    boards = [labels[0] for labels in temporal["/pitch/scoreboard"]["Points2D:labels"]]
    assert boards == scoreboard_texts(log)
    assert boards[0].startswith("formation 0 : 0 formation-weak  |  1st half  |  cycle 0  |  before_kick_off")
    stopped = int(np.flatnonzero(arrays["stoppage"] > 0)[1])
    assert f"cycle {arrays['time'][stopped]} +{arrays['stoppage'][stopped]}" in boards[stopped]
    assert "2nd half" in boards[-1] and boards[-1].endswith("time_over")
    # the referee's calls as they happen, and the match panel at each call
    texts = [t[0] for t in temporal["/referee"]["TextLog:text"]]
    for call in ("kick_off_l", "play_on", "half_time", "kick_off_r", "time_up", "time_over"):
        assert any(text.endswith(f": {call}") for text in texts), call
    assert texts[-1].startswith("final score: formation")
    documents = [d[0] for d in temporal["/match"]["TextDocument:text"]]
    assert len(documents) == len({0, log.cycles, *(c[0] for c in log.header["calls"])})
    assert "| kick_off_l | 1 |" in documents[-1] and "time_over" in documents[-1] and "`formation-weak`" in documents[0]
    # each player's executed commands
    types = [v[0] for v in temporal["/action/type/R11"]["Scalars:scalars"]]
    assert types == arrays["commands"][:, 21, 0].tolist()
