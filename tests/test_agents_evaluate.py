"""Evaluation plays exactly the trials asked, the same trials as the reference loop, and its tests
tell different policies apart and identical ones not."""

import json

import teachers
from agents.hfo.evaluate import compare, evaluate, outcome_test, summarize, two_proportion_test
from agents.hfo.rollout import play
from league import cli
from sim.hfo import HFOConfig, run_trials


def test_exactly_the_trials_asked_and_the_same_as_run_trials():
    config = HFOConfig(trials=37, seed=12)
    summary = evaluate(teachers.make("teacher"), [teachers.make("goalie")], config, slots=8)
    records = summary["records"]
    assert summary["trials"] == 37 and [r.trial for r in records] == list(range(37))
    reference = [
        run_trials(config, [teachers.make("teacher"), teachers.make("goalie")], trials=1, first_trial=i)[0]
        for i in (0, 17, 36)
    ]
    assert [records[i].summary() for i in (0, 17, 36)] == [r.summary() for r in reference]
    # the slot count does not change any trial
    other = play(config, [teachers.make("teacher"), teachers.make("goalie")], slots=5).records
    assert [r.summary() for r in other] == [r.summary() for r in records]


def test_tests_between_policies():
    config = HFOConfig(trials=60, seed=3, fullstate=True)  # the teacher scores about 50% there, random none
    teacher = evaluate(teachers.make("teacher"), [teachers.make("goalie")], config)
    again = summarize(evaluate(teachers.make("teacher"), [teachers.make("goalie")], config)["records"])
    random = evaluate(teachers.make("random"), [teachers.make("goalie")], config)
    same, different = compare([("teacher", teacher), ("again", again), ("random", random)])
    assert same["p_goal"] == 1.0 and same["p_outcomes"] == 1.0
    assert different["p_goal"] < 1e-3 and different["p_outcomes"] < 1e-3
    assert different["goal_difference"] < 0
    z, p = two_proportion_test(45, 100, 30, 100)
    assert 2.1 < z < 2.2 and 0.02 < p < 0.04  # z = 0.15 / sqrt(0.375 * 0.625 * 0.02)
    assert outcome_test(teacher, teacher)[1] == 1.0


def test_evaluate_command_json(capsys):
    assert (
        cli.main(["evaluate", "--policy", "teacher", "--policy", "random", "--trials", "23", "--seed", "4", "--json"])
        == 0
    )
    output = json.loads(capsys.readouterr().out)
    assert [p["trials"] for p in output["policies"]] == [23, 23]
    assert sum(o["count"] for o in output["policies"][1]["outcomes"].values()) == 23
    assert output["tests"][0]["a"] == "teacher" and 0.0 <= output["tests"][0]["p_goal"] <= 1.0


def test_unknown_policy_is_a_clear_error(capsys):
    assert cli.main(["evaluate", "--policy", "nobody", "--trials", "2"]) == 2
    assert "unknown policy 'nobody'" in capsys.readouterr().err
