"""PettingZoo's conventions for sim.hfo_v0: env() is the AEC env, raw_env, space dicts, state(),
copies that play on as the original, and SuperSuit's vector-env pipeline into Stable-Baselines3."""

import copy
import pickle

import numpy as np
import pytest
import stable_baselines3
import supersuit
import torch
from pettingzoo import AECEnv, ParallelEnv
from pettingzoo.test import api_test, parallel_api_test, state_test
from pettingzoo.utils.conversions import aec_to_parallel, parallel_to_aec_wrapper

from sim import hfo_v0


@pytest.mark.parametrize(
    "offense, defense, action_set",
    [(1, 1, "low"), (2, 2, "low"), (2, 1, "low_box"), (2, 2, "high"), (2, 1, "mid")],
)
def test_api_test_passes_on_the_aec_env(offense, defense, action_set):
    env = hfo_v0.env(offense_agents=offense, defense_agents=defense, action_set=action_set)
    assert isinstance(env, AECEnv)
    api_test(env, num_cycles=300)


def test_parallel_api_test_passes_with_the_box_actions():
    parallel_api_test(hfo_v0.parallel_env(offense_agents=2, defense_agents=2, action_set="low_box"), num_cycles=200)


def test_parallel_api_test_passes_with_the_high_level_actions():
    env = hfo_v0.parallel_env(offense_agents=2, defense_agents=2, action_set="high", features="high")
    assert env.action_spaces["offense_1"].n == 4 + 1 and env.action_spaces["defense_2"].n == 7 + 2
    parallel_api_test(env, num_cycles=200)


def test_raw_env_and_the_conversions_lead_back_to_the_parallel_env():
    raw = hfo_v0.raw_env(offense_agents=2, defense_agents=1)
    assert isinstance(raw, parallel_to_aec_wrapper) and isinstance(raw.unwrapped, hfo_v0.HFOParallelEnv)
    parallel = aec_to_parallel(hfo_v0.env(offense_agents=2, defense_agents=1))
    assert isinstance(parallel, ParallelEnv) and parallel.possible_agents == raw.possible_agents


def test_space_dicts_are_the_spaces_the_methods_give():
    env = hfo_v0.parallel_env(offense_agents=2, defense_agents=3, action_set="low_box")
    assert list(env.observation_spaces) == list(env.action_spaces) == env.possible_agents
    for agent in env.possible_agents:
        assert env.observation_space(agent) is env.observation_spaces[agent]
        assert env.action_space(agent) is env.action_spaces[agent]
    assert env.observation_spaces["offense_1"].shape == (58 + 9 * 1 + 9 * 3 + 1,)
    assert env.action_spaces["defense_3"].shape == (8,)


def test_state_is_the_scaled_world_and_passes_the_state_test():
    state_test(hfo_v0.env(offense_agents=2, defense_agents=1), hfo_v0.parallel_env(offense_agents=2, defense_agents=1))
    env = hfo_v0.parallel_env(offense_agents=1, defense_agents=1)
    env.reset(seed=0)
    players = np.array([[12.0, 20.0], [50.0, 0.0]])
    env.game.world.set_state(np.array([30.0, -8.0]), np.array([1.5, 0.0]), players, [90.0, 0.0])
    state = env.state()
    assert env.state_space.shape == state.shape == (4 + 7 * 2,) and state.dtype == np.float32
    np.testing.assert_allclose(state[:4], [0.5, -0.2, 0.5, 0.0], atol=1e-6)  # ball: 60 m, 40 m, 3 m/cycle
    np.testing.assert_allclose(state[4:11], [0.2, 0.5, 0.0, 0.0, 0.0, 1.0, 1.0], atol=1e-6)  # offense_1
    np.testing.assert_allclose(state[11:], [50 / 60, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0], atol=1e-6)  # the goalie


def _play(env, actions):
    """Observations, rewards, outcomes and states, resetting whenever a trial ends."""
    out = []
    for action in actions:
        if not env.agents:
            env.reset()
        observations, rewards, _, _, infos = env.step(action)
        out.append(
            (
                np.concatenate(list(observations.values())).tobytes(),
                tuple(rewards.values()),
                infos["offense_1"]["outcome"],
                env.state().tobytes(),
            )
        )
    return out


def test_copies_made_mid_trial_play_on_as_the_original():
    env = hfo_v0.parallel_env(offense_agents=2, defense_agents=2, action_set="low_box")
    env.reset(seed=5)
    rng = np.random.default_rng(0)
    actions = [{agent: rng.uniform(-1, 1, 8).astype(np.float32) for agent in env.possible_agents} for _ in range(700)]
    for action in actions[:10]:
        env.step(action)
    deep, pickled = copy.deepcopy(env), pickle.loads(pickle.dumps(env))
    expected = _play(env, actions[10:])
    assert sum(outcome != "IN_GAME" for _, _, outcome, _ in expected) >= 2  # trials ended and began again
    assert _play(deep, actions[10:]) == expected
    assert _play(pickled, actions[10:]) == expected


def test_copies_of_a_never_reset_env_draw_their_own_seeds():
    env = hfo_v0.parallel_env()
    copies = [pickle.loads(pickle.dumps(env)) for _ in range(3)]
    seeds = {c.reset()[1]["offense_1"]["trial_seed"] for c in copies}
    assert len(seeds) == 3


def test_sb3_trains_a_shared_policy_on_2v2_through_supersuit():
    """SuperSuit makes a vector env of the four players and copies it (pickle); PPO trains one
    policy that every player uses."""
    torch.set_num_threads(1)
    env = hfo_v0.parallel_env(offense_agents=2, defense_agents=2, action_set="low_box")
    vec = supersuit.pettingzoo_env_to_vec_env_v1(env)
    vec = supersuit.concat_vec_envs_v1(vec, 2, num_cpus=0, base_class="stable_baselines3")
    assert vec.num_envs == 8
    # SuperSuit's ConcatVecEnv has no seed(): seed it by resetting it (copy i gets seed + i)
    vec.venv.reset(seed=0)
    model = stable_baselines3.PPO("MlpPolicy", vec, n_steps=128, batch_size=256, n_epochs=2, device="cpu")
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(total_timesteps=2048)
    assert model.num_timesteps >= 2048
    assert any(not torch.equal(a, b) for a, b in zip(before, model.policy.parameters(), strict=True))
    assert len({copy_.par_env.current_seed for copy_ in vec.venv.vec_envs}) == 2  # they play different trials
    action, _ = model.predict(vec.reset(), deterministic=True)
    assert action.shape == (8, 8) and np.all(np.abs(action) <= 1.0)
