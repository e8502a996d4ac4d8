"""The PettingZoo and Gymnasium APIs over the HFO engine."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test, parallel_seed_test

import teachers  # noqa: F401 - registers the Gymnasium ids
from sim import hfo_v0
from sim.hfo import HFOConfig, run_trials

LINE_UPS = [(1, 0), (1, 1), (2, 1), (2, 2), (3, 3), (4, 4)]


@pytest.mark.parametrize("offense, defense", LINE_UPS)
def test_parallel_api_and_seed_tests_pass(offense, defense):
    parallel_api_test(hfo_v0.parallel_env(offense_agents=offense, defense_agents=defense), num_cycles=150)
    parallel_seed_test(lambda: hfo_v0.parallel_env(offense_agents=offense, defense_agents=defense), num_cycles=80)


def test_observation_sizes_follow_hfo_layout():
    env = hfo_v0.parallel_env(offense_agents=2, defense_agents=3)
    observations, _ = env.reset(seed=0)
    assert observations["offense_1"].shape == (58 + 9 * 1 + 9 * 3 + 1,)
    assert observations["defense_1"].shape == (58 + 9 * 2 + 9 * 2 + 1,)
    high = hfo_v0.parallel_env(offense_agents=1, defense_agents=0, features="high")
    observations, _ = high.reset(seed=0)
    assert observations["offense_1"].shape == (12,)


def test_env_plays_the_same_trials_as_the_fast_loop():
    config = HFOConfig(trials=3, seed=21)
    policies = [teachers.make("teacher"), teachers.make("goalie")]
    records = run_trials(config, policies)
    env = hfo_v0.parallel_env(offense_agents=1, defense_agents=1)
    for trial, record in enumerate(records):
        observations, infos = env.reset(seed=21) if trial == 0 else env.reset()
        for index, (policy, spec) in enumerate(zip(policies, env.game.specs, strict=True)):
            policy.reset(spec, seed=infos["offense_1"]["trial_seed"] + index)  # as run_trials does
        cycles = 0
        while env.agents:
            actions = {
                agent: policy.act(observations[agent].astype(np.float64))
                for agent, policy in zip(env.possible_agents, policies, strict=True)
            }
            observations, _, _, _, infos = env.step(actions)
            cycles += 1
        assert infos["offense_1"]["outcome"] == record.outcome.name
        assert infos["offense_1"]["is_success"] == (record.outcome.name == "GOAL")
        assert infos["defense_1"]["is_success"] == (record.outcome.name != "GOAL")
        assert cycles == record.cycles


def test_reward_none_is_zero_and_goal_reward_signs():
    env = hfo_v0.parallel_env(offense_agents=1, defense_agents=1, reward="none")
    observations, _ = env.reset(seed=3)
    ball_angle = np.degrees(np.arctan2(observations["offense_1"][51], observations["offense_1"][52]))
    _, rewards, _, _, _ = env.step({"offense_1": (0, np.array([100.0, ball_angle]))})
    assert set(rewards.values()) == {0.0}
    env = hfo_v0.parallel_env(offense_agents=1, defense_agents=0, reward="goal", deterministic=True)
    env.reset(seed=0)
    env.game.world.set_state(np.array([50.0, 0.0]), np.array([2.0, 0.0]), np.array([[30.0, 20.0]]), [0.0])
    _, rewards, terminations, _, infos = env.step({})
    while not terminations["offense_1"]:
        _, rewards, terminations, _, infos = env.step({})
    assert infos["offense_1"]["outcome"] == "GOAL" and rewards["offense_1"] == 1.0
    assert infos["offense_1"]["is_success"]


def test_the_default_shaped_reward_rewards_approaching_the_ball():
    env = hfo_v0.parallel_env(offense_agents=1, defense_agents=1, deterministic=True)
    env.reset(seed=3)
    total = 0.0
    for _ in range(5):
        world = env.game.world
        (x, y), (bx, by) = world.position[1], world.position[0]
        ball_angle = (np.degrees(np.arctan2(by - y, bx - x)) - world.body_angle[0] + 180.0) % 360.0 - 180.0
        _, rewards, _, _, _ = env.step({"offense_1": (0, np.array([100.0, ball_angle]))})
        assert rewards["defense_1"] == -rewards["offense_1"]
        total += rewards["offense_1"]
    assert total > 0


def test_rgb_render_draws_the_pitch():
    from sim import render

    env = hfo_v0.parallel_env(offense_agents=2, defense_agents=2, render_mode="rgb_array")
    env.reset(seed=0)
    players = [(20.0, -10.0), (40.0, 20.0), (51.0, 0.0), (45.0, -20.0)]  # offense 1, 2; goalie; defender
    env.game.world.set_state(np.array([30.0, 10.0]), np.zeros(2), np.array(players), [0.0] * 4)
    frame = env.render()
    # half a pitch, 8 pixels a metre, from 2 m behind the halfway line and 2 m beyond the touch lines
    half_length, half_width = 52.5, 34.0
    assert frame.dtype == np.uint8 and frame.shape == (int((2 * half_width + 4) * 8), int((half_length + 5) * 8), 3)

    def at(x, y):
        return tuple(frame[int((y + half_width + 2) * 8), int((x + 2) * 8)])

    assert at(30.0, 10.0) == render.BALL
    assert [at(x, y) for x, y in players] == [render.OFFENSE, render.OFFENSE, render.GOALIE, render.DEFENSE]
    assert at(21.2, -10.0) == (0, 0, 0)  # offense 1's heading mark, 1.2 m ahead along body angle 0
    lines = [(0.0, 5.0), (20.0, -half_width), (20.0, half_width), (half_length, -20.0), (36.0, 15.0), (9.15, 0.0)]
    assert [at(x, y) for x, y in lines] == [render.LINE] * len(lines)  # halfway, touch, goal, box lines, circle
    assert at(half_length + 1.0, 0.0) == (200, 200, 200)  # inside the goal
    assert at(10.0, 25.0) == at(50.0, 30.0) == at(53.0, 20.0) == render.GRASS


def test_gymnasium_env_passes_check_env_and_rewards_by_default():
    env = gym.make("touchline/HFO-v0")
    check_env(env.unwrapped)
    observation, info = env.reset(seed=1)
    assert observation.shape == (68,) and info["outcome"] == "IN_GAME" and not info["is_success"]
    rewards = []
    terminated = truncated = False
    while not (terminated or truncated):
        observation, reward, terminated, truncated, info = env.step((0, np.array([100.0, 0.0], np.float32)))
        rewards.append(reward)
    assert info["outcome"] in {"GOAL", "CAPTURED_BY_DEFENSE", "OUT_OF_BOUNDS", "OUT_OF_TIME"}
    assert info["is_success"] == (info["outcome"] == "GOAL")
    assert any(rewards)  # the shaped reward: a user of the README's example does not learn from zeros


def test_unknown_action_set_and_reward_are_refused():
    with pytest.raises(ValueError, match="action_set must be one of"):
        hfo_v0.parallel_env(action_set="high_box")
    with pytest.raises(ValueError, match="reward must be one of"):
        gym.make("touchline/HFO-v0", reward="dense")
