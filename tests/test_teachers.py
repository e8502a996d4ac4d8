"""The hand-coded policies: what they do, and how strong they are against the goalie."""

from collections import Counter

import numpy as np
import pytest

import teachers
from league.stats import wilson_interval
from sim.actions import ActionType
from sim.hfo import HFOConfig, Outcome, run_trials


def goal_rate(offense: str, trials: int, seed: int, defense: int = 1) -> tuple[int, int]:
    config = HFOConfig(offense=1, defense=defense, trials=trials, seed=seed)
    defenders = [teachers.make("goalie")] + [teachers.make("defender") for _ in range(defense - 1)]
    records = run_trials(config, [teachers.make(offense)] + defenders)
    return sum(r.outcome == Outcome.GOAL for r in records), trials


def test_thesis_teacher_never_turns_or_tackles():
    used = Counter()

    class Watched(teachers.ThesisTeacher):
        def act(self, observation):
            action = super().act(observation)
            used[ActionType(action.type)] += 1
            return action

    run_trials(HFOConfig(trials=20, seed=2), [Watched(), teachers.make("goalie")])
    assert set(used) <= {ActionType.DASH, ActionType.KICK} and used[ActionType.KICK] > 0


def test_goalie_is_calibrated_for_the_thesis_teacher():
    """The thesis's teacher scored 44.37% against HFO's goalie (docs/REFERENCES.md); against
    Touchline's goalie in the real HFO it scores about 40% (bench/vs_hfo.py, docs/FIDELITY.md): in
    Touchline the same pairing must score 30% to 60%."""
    goals, trials = goal_rate("teacher", 400, seed=101)
    low, high = wilson_interval(goals, trials)
    assert 0.30 <= low and high <= 0.60, (goals, trials)


def test_stronger_offense_beats_the_thesis_teacher():
    strong, trials = goal_rate("offense", 300, seed=202)
    thesis, _ = goal_rate("teacher", 300, seed=202)
    strong_low, _ = wilson_interval(strong, trials)
    _, thesis_high = wilson_interval(thesis, trials)
    assert strong_low > thesis_high, (strong, thesis)


def test_random_agent_rarely_scores_and_is_reproducible():
    goals, _ = goal_rate("random", 50, seed=3)
    assert goals <= 2
    first = run_trials(HFOConfig(trials=3, seed=4), [teachers.make("random"), teachers.make("goalie")])
    second = run_trials(HFOConfig(trials=3, seed=4), [teachers.make("random"), teachers.make("goalie")])
    assert [(r.outcome, r.cycles) for r in first] == [(r.outcome, r.cycles) for r in second]


def test_defenders_make_scoring_harder():
    alone, trials = goal_rate("offense", 150, seed=5, defense=1)
    guarded, _ = goal_rate("offense", 150, seed=5, defense=3)
    assert guarded < alone


def test_make_knows_names_and_module_paths():
    assert isinstance(teachers.make("teachers:Teacher"), teachers.ThesisTeacher)
    with pytest.raises(ValueError, match="unknown policy"):
        teachers.make("nobody")
    with pytest.raises(ValueError, match="cannot load"):
        teachers.make("nowhere.module:Thing")


def test_teachers_decide_from_the_observation_alone():
    config = HFOConfig(trials=1, seed=9)
    policy = teachers.make("offense")
    policy.reset(config.seat_specs()[0])
    observation = np.zeros(68)
    observation[0:2] = 1
    observation[50] = -1  # no ball known: it looks around instead of guessing
    assert policy.act(observation).type == ActionType.TURN


def test_a_defender_on_the_ball_traps_it_for_the_capture():
    """HFO captures after two cycles of defense possession: a defender that cleared the ball instead
    would turn its tackles into OUT_OF_BOUNDS."""
    from scenarios import place

    from sim.hfo import HFOGame

    game = HFOGame(HFOConfig(offense=1, defense=2, deterministic=True))
    game.reset(0)
    place(
        game,
        ball=(40.0, 10.0),
        players=[(20.0, -20.0), (52.5, 0.0), (40.8, 10.0)],
        angles=[0.0, 180.0, 180.0],
        ball_velocity=(0.8, 0.3),
    )
    policies = [teachers.make("teacher"), teachers.make("goalie"), teachers.make("defender")]
    for policy, spec in zip(policies, game.specs, strict=True):
        policy.reset(spec, seed=0)
    observations = game.observations()
    for _ in range(5):
        result = game.step([p.act(o) for p, o in zip(policies, observations, strict=True)])
        observations = result.observations
        if result.status != Outcome.IN_GAME:
            break
    assert result.status == Outcome.CAPTURED_BY_DEFENSE
