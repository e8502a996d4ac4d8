"""The hand-coded policies: what they do, and how strong they are against the goalie."""

from collections import Counter

import numpy as np
import pytest

import teachers
from league.stats import wilson_interval
from sim.actions import ActionType, Turn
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
    """Touchline's goalie stands in for HFO's goalie npc (agent2d's, ``teachers.goalie``): in the
    real HFO, noise on, the thesis teacher scores 23.5% against the npc (bench/vs_hfo.py, 200 trials
    of seed 500, docs/FIDELITY.md "The goalie"); in Touchline against Touchline's goalie it must
    score 15% to 33%."""
    goals, trials = goal_rate("teacher", 400, seed=101)
    low, high = wilson_interval(goals, trials)
    assert 0.15 <= low and high <= 0.33, (goals, trials)


def test_against_agent2ds_goalie_the_thesis_teacher_outscores_the_offense_with_fullstate():
    """In the thesis's setting (--fullstate) HFO's goalie npc stops the offense's corner shots from
    22 m more often than the teacher's close ones: 18.5% against 42.0% in the real HFO (200 trials of
    seed 500); Touchline's goalie must keep that order."""
    config = HFOConfig(trials=200, seed=202, fullstate=True)
    offense = sum(
        r.outcome == Outcome.GOAL for r in run_trials(config, [teachers.make("offense"), teachers.make("goalie")])
    )
    thesis = sum(
        r.outcome == Outcome.GOAL for r in run_trials(config, [teachers.make("teacher"), teachers.make("goalie")])
    )
    _, offense_high = wilson_interval(offense, config.trials)
    thesis_low, _ = wilson_interval(thesis, config.trials)
    assert thesis_low > offense_high, (thesis, offense)


def _goalie_game(ball, players, angles, ball_velocity=(0.0, 0.0)):
    """A deterministic 1v1 with the state set: positions in the offense's frame (the goalie's goal at
    x = +52.5)."""
    from scenarios import place

    from sim.hfo import HFOGame

    game = HFOGame(HFOConfig(deterministic=True, fullstate=True, start_noops=0))
    game.reset(0)
    place(game, ball=ball, players=players, angles=angles, ball_velocity=ball_velocity)
    goalie = teachers.make("goalie")
    goalie.reset(game.specs[1], seed=0)
    return game, goalie


def test_the_goalie_catches_a_slow_ball_rolling_at_it():
    """It runs at the ball (Body_Intercept) and catches it once it is within the catchable area."""
    game, goalie = _goalie_game(
        ball=(47.0, 0.5), players=[(20.0, -20.0), (50.0, 0.0)], angles=[0.0, 180.0], ball_velocity=(0.3, 0.0)
    )
    observations, used = game.observations(), []
    for _ in range(20):
        action = goalie.act(observations[1])
        used.append(ActionType(action.type))
        result = game.step([Turn(0.0), action])
        observations = result.observations
        if result.status != Outcome.IN_GAME:
            break
    assert result.status == Outcome.CAPTURED_BY_DEFENSE
    assert used[-1] == ActionType.CATCH


def test_the_goalie_moves_across_to_block_the_line_of_a_shot():
    """An attacker holding the ball at (35, 10): agent2d's goalie goes to where the line from the ball
    to a point 7 m behind its goal centre crosses x = 49.8 (Bhv_GoalieBasicMove::getTargetPoint),
    y = 10 * 9.7 / 24.5 = 3.96, from its start at the other side of the goal."""
    game, goalie = _goalie_game(ball=(35.0, 10.0), players=[(34.5, 10.0), (49.8, -3.0)], angles=[0.0, 180.0])
    observations = game.observations()
    for _ in range(40):
        result = game.step([Turn(0.0), goalie.act(observations[1])])
        observations = result.observations
        assert result.status == Outcome.IN_GAME
    x, y = game.world.position[2]
    assert abs(x - 49.8) < 0.8 and abs(y - 10.0 * 9.7 / 24.5) < 0.8, (x, y)


def test_the_goalie_stays_inside_its_penalty_area():
    from sim.hfo import HFOGame

    config = HFOConfig(trials=8, seed=12)
    game = HFOGame(config)
    for trial in range(config.trials):
        game.reset(trial)
        policies = [teachers.make("offense"), teachers.make("goalie")]
        for policy, spec in zip(policies, game.specs, strict=True):
            policy.reset(spec, seed=trial)
        observations, status = game.observations(), Outcome.IN_GAME
        while status == Outcome.IN_GAME:
            result = game.step([p.act(o) for p, o in zip(policies, observations, strict=True)])
            observations, status = result.observations, result.status
            x, y = game.world.position[2]
            assert x >= 52.5 - 16.5 and abs(y) <= 40.32 / 2, (trial, x, y)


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
