"""One policy registry for every command: registered names (HFO and arena teachers), module:Class
and checkpoint files resolve the same way in hfo, evaluate, record, play and serve; bad specs get
one error that names the problem and the known names."""

import json
import subprocess
import sys

import numpy as np
import pytest

import teachers
from agents.hfo.policy import LearnedPolicy, load_policy
from agents.hfo.rollout import collect
from agents.hfo.train import TrainConfig, train
from agents.policies import resolve_policy, seat_kind
from league import cli
from sim.arenas import GridWorld
from sim.hfo import HFOConfig, run_trials
from sim.params import ConfigError
from sim.policy import Policy


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    folder = tmp_path_factory.mktemp("registry")
    data = collect(HFOConfig(offense=1, defense=1, seed=7), [teachers.make("teacher"), teachers.make("goalie")], 200)
    cfg = TrainConfig(name="tiny", model="mlp", hidden=(8,), max_epochs=2, batch_size=32, time_limit=20.0)
    train(cfg, data, out=folder / "tiny.pt", progress=False)
    return folder / "tiny.pt"


def test_names_and_module_paths_resolve_to_policies():
    assert isinstance(resolve_policy("teacher"), teachers.ThesisTeacher)
    assert isinstance(resolve_policy("teachers:Teacher"), teachers.ThesisTeacher)
    assert [seat_kind(name) for name in ("goalie", "grid-teacher", "teachers:Teacher")] == ["hfo", "arena", "any"]


def test_arena_teachers_are_built_on_the_arena_they_read():
    world = GridWorld(5, start=1, target=3)
    policy = resolve_policy("grid-teacher", arena=world)
    assert isinstance(policy, teachers.GridTeacher) and policy.act(None) == 3  # RIGHT, toward the target
    assert resolve_policy("room-teacher-memoryless", arena=object()).memoryless


def test_unknown_names_and_broken_checkpoints_name_the_problem(tmp_path):
    with pytest.raises(ConfigError, match="unknown policy 'nobody'; known: teacher, offense") as error:
        resolve_policy("nobody")
    assert "grid-teacher" in str(error.value) and "checkpoint file (.pt)" in str(error.value)
    broken = tmp_path / "broken.pt"
    broken.write_bytes(b"not a checkpoint")
    with pytest.raises(ConfigError, match="broken.pt"):
        resolve_policy(str(broken))
    with pytest.raises(ConfigError, match="cannot load policy 'nowhere.module:Thing'"):
        resolve_policy("nowhere.module:Thing")


def test_a_policy_for_the_other_kind_of_seat_is_refused(checkpoint):
    with pytest.raises(ConfigError, match="'grid-teacher' plays arena seats"):
        resolve_policy("grid-teacher")
    with pytest.raises(ConfigError, match="'goalie' plays HFO seats"):
        resolve_policy("goalie", arena=GridWorld(5))
    with pytest.raises(ConfigError, match="is an HFO policy"):
        resolve_policy(str(checkpoint), arena=GridWorld(5))


def test_a_class_without_act_is_not_a_policy():
    class Unfinished(Policy):
        pass

    with pytest.raises(TypeError, match="abstract"):
        Unfinished()
    sys.modules[__name__].Unfinished = Unfinished
    try:
        with pytest.raises(ConfigError, match="does not implement act"):
            resolve_policy(f"{__name__}:Unfinished")
    finally:
        del sys.modules[__name__].Unfinished


def test_only_learned_policies_decide_in_batches(checkpoint):
    assert not any(factory().batched for factory in teachers.BUILTIN.values())
    assert resolve_policy(str(checkpoint)).batched and LearnedPolicy.batched
    policy = resolve_policy("random")
    policy.reset(HFOConfig().seat_specs()[0], seed=1)
    actions = policy.act_batch(np.zeros((4, 68)), np.ones(4, bool))
    assert actions.shape == (4, 3)


def test_hfo_plays_a_checkpoint_exactly_as_run_trials_does(checkpoint, capsys):
    """`touchline hfo --offense x.pt` takes the same specs as serve, play and evaluate."""
    assert cli.main(["hfo", "--offense", str(checkpoint), "--trials", "12", "--seed", "3", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    records = run_trials(HFOConfig(trials=12, seed=3), [load_policy(checkpoint), teachers.make("goalie")])
    counts = {outcome: sum(r.outcome.name == outcome for r in records) for outcome in summary["outcomes"]}
    assert {k: v["count"] for k, v in summary["outcomes"].items()} == counts
    assert summary["offense"] == [str(checkpoint)]


def test_every_command_gives_the_same_error_for_an_unknown_policy(capsys, tmp_path):
    for argv in (
        ["hfo", "--offense", "nobody", "--trials", "1"],
        ["evaluate", "--policy", "nobody", "--trials", "1"],
        ["record", "--policy", "nobody", "--samples", "1", "--out", str(tmp_path / "demo")],
    ):
        assert cli.main(argv) == 2
        assert f"touchline {argv[0]}: unknown policy 'nobody'; known: teacher" in capsys.readouterr().err


def test_play_refuses_a_broken_checkpoint_before_joining(tmp_path):
    broken = tmp_path / "model.pt"
    broken.write_bytes(b"\x00" * 10)
    result = subprocess.run(
        [sys.executable, "-m", "league.cli", "play", "--policy", str(broken), "--team", "offense", "--wait", "1"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2
    assert "model.pt" in result.stderr


def test_the_high_level_teachers_are_names_every_command_takes(capsys):
    """`touchline hfo --offense highlevel-scripted` plays HFO's high-level actions, as run_trials does
    with the same policy built from its class."""
    from teachers.highlevel import ScriptedHighLevel

    assert isinstance(resolve_policy("highlevel-scripted"), ScriptedHighLevel)
    assert cli.main(["hfo", "--offense", "highlevel-scripted", "--trials", "4", "--seed", "3", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    records = run_trials(HFOConfig(trials=4, seed=3), [ScriptedHighLevel(), teachers.make("goalie")])
    counts = {outcome: sum(r.outcome.name == outcome for r in records) for outcome in summary["outcomes"]}
    assert counts == {name: entry["count"] for name, entry in summary["outcomes"].items()}
    assert counts["GOAL"] + counts["CAPTURED_BY_DEFENSE"] > 0  # the high-level actions kick the ball
