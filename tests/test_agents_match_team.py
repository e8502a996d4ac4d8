"""Learned teams for full matches (agents.match_team): demonstrations from the formation team,
MLP and LSTM players per role or shared, DAgger's relabelled states, checkpoints that play a
match or are refused by name, and a learned team entered in a league season."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from agents import match_team
from agents.hfo.encoding import make_encoding
from league import season as seasons
from sim.actions import ActionType
from sim.match import MatchRules
from sim.match_game import MatchGame, Move, play_match
from sim.params import ConfigError
from sim.soccer_v0 import IS_GOALIE
from teachers.teams import make_team

HALF = 150


@pytest.fixture(scope="module")
def demos():
    return match_team.record("formation", matches=1, half_time=HALF, seed=4)


@pytest.fixture(scope="module")
def checkpoints(demos):
    return {
        (model, groups): match_team.train(
            demos,
            model=model,
            groups=groups,
            epochs=20 if model == "mlp" else 4,
            hidden=(100, 50),
            normal_time=2 * HALF,
        )
        for model, groups in (("mlp", "roles"), ("mlp", "all"), ("mlp", "positions"), ("lstm", "roles"))
    }


def test_demonstrations_are_each_players_in_play_commands_by_role(demos):
    assert sorted(demos) == list(range(11))
    for seat, sequences in demos.items():
        assert len(sequences) >= 2  # both sides' player of this seat, at least one stretch each
        for observations, commands in sequences:
            assert observations.shape == (len(commands), 87) and commands.shape[1] == 3
            assert np.all(observations[:, IS_GOALIE] == (1.0 if seat == 0 else 0.0))
            assert set(commands[:, 0].astype(int)) <= {int(kind) for kind in ActionType}
            assert np.all(np.abs(commands[:, 1]) <= 100.0) and np.all(np.abs(commands[:, 2]) <= 180.0)
    # only the goalie may catch
    assert not any((c[:, 0] == ActionType.CATCH).any() for seat in range(1, 11) for _, c in demos[seat])
    assert match_team.samples(demos)["field"] > 5 * match_team.samples(demos)["goalie"]


def test_against_other_opponents_only_the_teachers_side_is_recorded(demos):
    against = match_team.record("formation", matches=1, half_time=HALF, seed=4, opponents=("chasers",))
    # the same match length, one side of eleven instead of two
    assert 0.3 < match_team.samples(against)["field"] / match_team.samples(demos)["field"] < 0.7
    assert all(len(against[seat]) >= 1 for seat in range(11))
    with pytest.raises(ConfigError, match="unknown team 'nobody'"):
        match_team.record("formation", matches=1, half_time=HALF, opponents=("nobody",))


def test_the_networks_learn_the_teachers_command_types_better_than_the_commonest(demos, checkpoints):
    encoding = make_encoding("typed")
    held_out = match_team.record("formation", matches=1, half_time=HALF, seed=11)
    pieces = [(obs, c, seat) for seat in range(1, 11) for obs, c in held_out[seat]]
    inputs = np.concatenate([match_team.features(obs, [seat] * len(obs)) for obs, _, seat in pieces])
    kinds = np.concatenate([c for _, c, _ in pieces])[:, 0].astype(int)
    commonest = np.bincount(kinds).max() / len(kinds)
    team = match_team.LearnedTeam.from_checkpoint(checkpoints[("mlp", "roles")])
    with torch.no_grad():
        outputs, _ = team.networks["field"](torch.from_numpy(inputs))
    predicted = encoding.decode(outputs.numpy())[:, 0].astype(int)
    accuracy = float((predicted == kinds).mean())
    assert accuracy > commonest + 0.1, (accuracy, commonest)


@pytest.mark.parametrize("model,groups", [("mlp", "roles"), ("mlp", "all"), ("mlp", "positions"), ("lstm", "roles")])
def test_a_saved_team_plays_a_match_of_legal_commands_the_same_way_twice(tmp_path, checkpoints, model, groups):
    path = match_team.save(checkpoints[(model, groups)], tmp_path / f"{model}.pt")
    rules = MatchRules(half_time=60, nr_extra_halfs=0, kick_off_wait=5)
    first = play_match(match_team.LearnedTeam(path), make_team("formation"), rules=rules, seed=2).summary()
    again = play_match(match_team.LearnedTeam(path), make_team("formation"), rules=rules, seed=2).summary()
    assert first["invalid"] == [0, 0]  # every command the networks gave was a legal one
    assert first["score"] == again["score"] and first["calls"] == again["calls"]
    assert first["left"] == model


def test_the_learned_team_takes_the_kick_off_places_and_its_lstm_state_restarts_there(checkpoints):
    team = match_team.LearnedTeam.from_checkpoint(checkpoints[("lstm", "roles")])
    game = MatchGame(rules=MatchRules(half_time=60, nr_extra_halfs=0), seed=1)
    team.reset(0, 11, 1)
    commands = team.act(game.views(0))
    assert all(isinstance(command, Move) for command in commands)  # before the kick-off: places
    assert team.states == {}
    while game.match.mode.name == "BEFORE_KICK_OFF":
        game.step(team.act(game.views(0)), make_team("formation").act(game.views(1)))
    team.act(game.views(0))
    assert set(team.states) == {("goalie", (0,)), ("field", tuple(range(1, 11)))}


def test_dagger_adds_the_learners_states_labelled_by_the_teacher(demos):
    logged = []
    checkpoint = match_team.dagger(
        "formation", iterations=1, matches=1, half_time=HALF, data=demos, epochs=1, hidden=(100, 50), log=logged.append
    )
    before, after = match_team.samples(demos), checkpoint["samples"]
    # one side's eleven players over one match were added: about half of the teacher's two sides
    assert 0.3 < (after["field"] - before["field"]) / before["field"] < 0.7, (before, after)
    assert checkpoint["dagger_iterations"] == 1 and len(logged) == 2


def test_bad_checkpoints_are_refused_by_name(tmp_path, checkpoints):
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(b"not a checkpoint")
    with pytest.raises(ConfigError, match="garbage.pt: not a team checkpoint"):
        match_team.LearnedTeam(garbage)
    with pytest.raises(ConfigError, match="no such team checkpoint"):
        match_team.LearnedTeam(tmp_path / "absent.pt")
    other = tmp_path / "other.pt"
    torch.save({"kind": "something-else"}, other)
    with pytest.raises(ConfigError, match="not a learned team checkpoint"):
        match_team.LearnedTeam(other)
    broken = dict(checkpoints[("mlp", "roles")], input_size=12)
    torch.save(broken, tmp_path / "broken.pt")
    with pytest.raises(ConfigError, match="broken.pt: a broken team checkpoint"):
        match_team.LearnedTeam(tmp_path / "broken.pt")
    with pytest.raises(ConfigError, match="unknown model"):
        match_team.train({seat: [] for seat in range(11)}, model="gru")
    with pytest.raises(ConfigError, match="unknown groups"):
        match_team.train({seat: [] for seat in range(11)}, groups="lines")
    with pytest.raises(ConfigError, match="no demonstrations"):
        match_team.train({seat: [] for seat in range(11)})


def test_a_learned_team_plays_in_a_league_season_by_its_checkpoint_path(tmp_path, checkpoints):
    (tmp_path / "teams").mkdir()
    match_team.save(checkpoints[("mlp", "all")], tmp_path / "teams" / "cloned.pt")
    path = tmp_path / "season.toml"
    lines = [
        "[season]",
        'name = "learned"',
        "seed = 1",
        f"teams = {json.dumps(['formation', 'teams/cloned.pt'])}",
        "legs = 2",
        "workers = 1",
        "[match]",
        "half_time = 40",
        "kick_off_wait = 5",
    ]
    path.write_text("\n".join(lines) + "\n")
    season = seasons.load(path)
    assert season.sources["cloned"] == str(tmp_path / "teams" / "cloned.pt")
    summary = seasons.run_season(season)
    assert summary.errors == []
    rows, _ = seasons.results(season.store, "learned")
    assert sorted((row["home"], row["away"]) for row in rows) == [("cloned", "formation"), ("formation", "cloned")]
    assert all(row["status"] == "DONE" for row in rows)
    table = {entry["team"]: entry for entry in seasons.table(rows)}
    assert table["cloned"]["P"] == 2
    path.write_text(path.read_text().replace("teams/cloned.pt", "teams/missing.pt"))
    with pytest.raises(ConfigError, match="missing.pt"):
        seasons.load(path)
