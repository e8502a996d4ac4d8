"""HFO's referee, placement and trial loop: scenario tests with exact states, noise off."""

import numpy as np
import pytest
from scenarios import place, scenario

import teachers
from sim.actions import NOOP, Dash
from sim.hfo import HFOConfig, HFOGame, Outcome, run_trials, trial_seed
from sim.params import ConfigError


def run_until_end(game, actions, limit=200):
    for _ in range(limit):
        result = game.step(actions)
        if result.status != Outcome.IN_GAME:
            return result.status
    return Outcome.IN_GAME


def test_ball_inside_the_posts_is_a_goal():
    game = scenario()
    place(game, ball=(50.0, 3.0), players=[(20.0, -20.0)], ball_velocity=(2.0, 0.0))
    assert run_until_end(game, [NOOP]) == Outcome.GOAL


def test_ball_just_outside_the_posts_is_out_of_bounds():
    game = scenario()
    place(game, ball=(50.0, 7.3), players=[(20.0, -20.0)], ball_velocity=(2.0, 0.0))
    assert run_until_end(game, [NOOP]) == Outcome.OUT_OF_BOUNDS


@pytest.mark.parametrize("ball, velocity", [((30.0, 33.0), (0.0, 1.5)), ((2.0, 0.0), (-1.5, 0.0))])
def test_ball_leaving_the_half_is_out_of_bounds(ball, velocity):
    game = scenario()
    place(game, ball=ball, players=[(20.0, -20.0)], ball_velocity=velocity)
    assert run_until_end(game, [NOOP]) == Outcome.OUT_OF_BOUNDS


def test_a_goalie_reaching_the_ball_captures_it():
    game = scenario(defense=1)
    place(game, ball=(48.0, 0.0), players=[(30.0, 20.0), (51.0, 0.0)], angles=[0.0, 180.0])
    assert run_until_end(game, [NOOP, Dash(100, 0)]) == Outcome.CAPTURED_BY_DEFENSE


def test_a_field_defender_needs_two_cycles_of_possession():
    game = scenario(defense=2)
    place(game, ball=(40.0, 10.0), players=[(20.0, -20.0), (52.0, 0.0), (40.0, 10.9)])
    assert game.step([NOOP, NOOP, NOOP]).status == Outcome.IN_GAME
    assert game.step([NOOP, NOOP, NOOP]).status == Outcome.CAPTURED_BY_DEFENSE


def test_untouched_ball_ends_out_of_time_after_100_cycles():
    game = scenario()
    place(game, ball=(30.0, 0.0), players=[(10.0, 0.0)])
    cycles = 0
    while game.step([NOOP]).status == Outcome.IN_GAME:
        cycles += 1
    assert game.status == Outcome.OUT_OF_TIME
    assert game.cycle == 100


def test_frames_per_trial_limits_a_trial():
    game = scenario(frames_per_trial=30)
    place(game, ball=(30.0, 0.0), players=[(29.0, 0.0)])  # kickable all along: never untouched
    assert run_until_end(game, [NOOP]) == Outcome.OUT_OF_TIME
    assert game.cycle == 30


def test_exactly_the_trials_asked_for():
    config = HFOConfig(trials=7, seed=3)
    records = run_trials(config, [teachers.make("teacher"), teachers.make("goalie")])
    assert [r.trial for r in records] == list(range(7))
    assert all(r.outcome != Outcome.IN_GAME for r in records)


def test_same_seed_gives_bit_identical_trajectories_with_noise_on():
    config = HFOConfig(trials=3, seed=11)
    first = run_trials(config, [teachers.make("teacher"), teachers.make("goalie")], record_trajectories=True)
    second = run_trials(config, [teachers.make("teacher"), teachers.make("goalie")], record_trajectories=True)
    for a, b in zip(first, second, strict=True):
        assert a.outcome == b.outcome and a.cycles == b.cycles
        for key in a.trajectory:
            assert np.array_equal(a.trajectory[key], b.trajectory[key]), key
    other = run_trials(
        config.replace(seed=12), [teachers.make("teacher"), teachers.make("goalie")], record_trajectories=True
    )
    assert not np.array_equal(first[0].trajectory["ball"][:5], other[0].trajectory["ball"][:5])


@pytest.mark.parametrize("offense, defense", [(1, 1), (2, 2)])
def test_a_trial_replays_alone_from_its_seed(offense, defense):
    config = HFOConfig(offense=offense, defense=defense, trials=12, seed=8)

    def policies():
        return (
            [teachers.make("offense") for _ in range(offense)]
            + [teachers.make("goalie")]
            + [teachers.make("defender") for _ in range(defense - 1)]
        )

    whole = run_trials(config, policies(), record_trajectories=True)
    for trial in range(config.trials):
        alone = run_trials(config, policies(), first_trial=trial, trials=1, record_trajectories=True)[0]
        assert alone.seed == whole[trial].seed == trial_seed(8, trial)
        for key, values in alone.trajectory.items():
            assert np.array_equal(values, whole[trial].trajectory[key]), (trial, key)


def test_placement_follows_hfo_ranges():
    game = HFOGame(HFOConfig(offense=3, defense=3))
    for seed in range(30):
        game.reset(seed)
        ball = game.world.position[0]
        assert 0.0 <= ball[0] <= 0.2 * 52.5 and abs(ball[1]) <= 0.8 * 34
        offense = game.world.position[1:4]
        assert np.all(offense[:, 0] >= -0.1) and np.all(np.abs(offense[:, 1]) <= 27.2)
        assert np.all(np.hypot(*(offense - ball).T) <= 10.5 + 1e-9)
        assert np.allclose(game.world.position[4], (52.5, 0.0))  # the goalie
        assert np.all(game.world.position[5:, 0] >= 42.0)


def test_bad_actions_never_raise_and_are_counted():
    game = HFOGame(HFOConfig())
    game.reset(1)
    bad = [(float("nan"), 1, 2), "kick", (99, 0, 0), (0, float("inf"), 0), None, (3, "x", 0), object()]
    for action in bad:
        result = game.step([action, NOOP])
        if result.status != Outcome.IN_GAME:
            game.reset(1)
    assert sum(game.invalid_actions) >= 1
    game.reset(2)
    game.step([(0, 1e9, -1e9), NOOP])
    assert "clipped" in game.last_invalid[0]


def test_a_policy_that_raises_plays_noop():
    class Broken(teachers.ThesisTeacher):
        def act(self, observation):
            raise RuntimeError("boom")

    records = run_trials(HFOConfig(trials=2), [Broken(), teachers.make("goalie")])
    assert all(r.invalid_actions == r.cycles for r in records)
    game = HFOGame(HFOConfig())
    game.reset(0)
    game.step([RuntimeError("boom"), NOOP])
    assert game.last_invalid[0] == "the policy raised RuntimeError: boom"


@pytest.mark.parametrize(
    "change",
    [{"offense": 0}, {"defense": 12}, {"ball_x_min": 0.5, "ball_x_max": 0.1}, {"features": "pixels"}, {"trials": -1}],
)
def test_bad_configs_are_refused_with_a_reason(change):
    with pytest.raises(ConfigError):
        HFOConfig().replace(**change)


def test_config_from_toml_names_unknown_keys(tmp_path):
    path = tmp_path / "hfo.toml"
    path.write_text("[hfo]\noffense = 2\nbogus = 1\n")
    with pytest.raises(ConfigError, match="bogus"):
        HFOConfig.from_toml(path)
    path.write_text("[hfo]\noffense = 'two'\n")
    with pytest.raises(ConfigError, match="offense"):
        HFOConfig.from_toml(path)
    path.write_text("[hfo\n")
    with pytest.raises(ConfigError, match="TOML"):
        HFOConfig.from_toml(path)
