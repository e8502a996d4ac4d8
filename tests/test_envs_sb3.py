"""Stable-Baselines3 on touchline/HFOBox-v0: its env checker accepts the env, the Box decodes to HFO's
low-level actions, PPO trains on it, and SB3 reads the outcome as a success; the same checker and PPO
on touchline/HFOHigh-v0 (HFO's high-level actions as a Discrete)."""

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.env_checker import check_env
from stable_baselines3.common.env_util import make_vec_env

import teachers  # noqa: F401 - registers the Gymnasium ids
from sim import hfo_v0
from sim.actions import ActionType


def test_sb3_check_env_accepts_the_box_env():
    env = gym.make("touchline/HFOBox-v0")
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (8,), np.float32)
    check_env(env.unwrapped)


def _box(kind: int, power: float, direction: float) -> np.ndarray:
    action = np.full(8, -1.0, np.float32)
    action[kind] = 0.5
    action[6:] = power, direction
    return action


@pytest.mark.parametrize("kind", list(ActionType))
def test_the_best_scored_type_is_played_with_scaled_parameters(kind):
    box = hfo_v0.parallel_env(offense_agents=1, defense_agents=1, action_set="low_box", deterministic=True)
    plain = hfo_v0.parallel_env(offense_agents=1, defense_agents=1, deterministic=True)
    box.reset(seed=4)
    plain.reset(seed=4)
    for _ in range(3):
        box.step({"offense_1": _box(kind, 0.5, -0.25)})
        plain.step({"offense_1": (int(kind), np.array([50.0, -45.0]))})
    np.testing.assert_array_equal(box.game.last_actions, plain.game.last_actions)
    np.testing.assert_array_equal(box.game.world.position, plain.game.world.position)


@pytest.mark.parametrize(
    "action, reason",
    [(np.full(8, np.nan, np.float32), "finite numbers"), (np.zeros(3, np.float32), "shape (3,)"), ("dash", "numbers")],
)
def test_an_unreadable_box_action_plays_noop_and_is_reported(action, reason):
    env = hfo_v0.parallel_env(offense_agents=1, defense_agents=0, action_set="low_box")
    env.reset(seed=0)
    _, _, _, _, infos = env.step({"offense_1": action})
    assert reason in infos["offense_1"]["invalid_action"]
    assert env.game.last_actions[0][0] == ActionType.NOOP and env.game.invalid_actions == [1]


def test_ppo_trains_on_the_box_env_and_logs_the_success_rate():
    torch.set_num_threads(1)
    env = make_vec_env("touchline/HFOBox-v0", n_envs=4, seed=0, env_kwargs={"frames_per_trial": 200})
    model = PPO("MlpPolicy", env, n_steps=256, batch_size=256, n_epochs=1, seed=0, device="cpu")
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(total_timesteps=2048)
    assert model.num_timesteps >= 2048
    assert any(not torch.equal(a, b) for a, b in zip(before, model.policy.parameters(), strict=True))
    episodes = [info["r"] for info in model.ep_info_buffer]
    assert episodes and any(episodes)  # the default shaped reward reached the learner
    assert len(model.ep_success_buffer) == len(episodes)  # SB3 read is_success at every episode's end


def test_sb3_check_env_accepts_the_high_level_env_and_ppo_trains_on_it():
    torch.set_num_threads(1)
    env = gym.make("touchline/HFOHigh-v0")
    assert env.action_space == gym.spaces.Discrete(4)  # MOVE, SHOOT, DRIBBLE, NOOP
    check_env(env.unwrapped)
    vec = make_vec_env("touchline/HFOHigh-v0", n_envs=1, seed=0, env_kwargs={"frames_per_trial": 100})
    model = PPO("MlpPolicy", vec, n_steps=256, batch_size=128, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=256)
    assert model.num_timesteps >= 256 and model.ep_info_buffer  # trials ended and were logged


def test_an_out_of_range_high_level_index_plays_noop_and_is_reported():
    env = gym.make("touchline/HFOHigh-v0").unwrapped
    env.reset(seed=0)
    _, _, _, _, info = env.step(7)
    assert "index 0..3" in info["invalid_action"]
    _, _, _, _, info = env.step(np.int64(1))
    assert info["invalid_action"] is None


@pytest.mark.parametrize("env_id, learner_action", [("touchline/HFOHigh-v0", 3), ("touchline/HFOBox-v0", None)])
def test_the_other_seats_play_their_own_commands(env_id, learner_action):
    """The goalie's low-level commands are played as they are, whatever the learner's action set
    (the Box env once handed them to the Box decoder, which refused every one: a goalie standing still)."""
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    env.action_space.seed(0)
    moved = False
    for _ in range(10):
        env.step(env.action_space.sample() if learner_action is None else learner_action)
        moved |= bool(np.any(env.parallel.game.last_actions[1] != (5, 0, 0)))
    assert env.parallel.game.invalid_actions[1] == 0
    assert moved
