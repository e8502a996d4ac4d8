"""Gymnasium conformance of the navigation arenas."""

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sim.arenas
import teachers  # noqa: F401 - registers the ids
from sim.arenas import ENV_IDS


@pytest.mark.parametrize("env_id", list(ENV_IDS))
def test_check_env_passes(env_id):
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=False)


@pytest.mark.parametrize("env_id", ["touchline/Grid5-v0", "touchline/RoomObject-v0"])
def test_two_instances_with_one_seed_agree(env_id):
    a, b = gym.make(env_id), gym.make(env_id)
    oa, _ = a.reset(seed=3)
    ob, _ = b.reset(seed=3)
    assert np.array_equal(oa, ob)
    actions = np.random.default_rng(0).integers(0, 3, size=30)
    for action in actions:
        ra, rb = a.step(int(action)), b.step(int(action))
        assert np.array_equal(ra[0], rb[0]) and ra[1:4] == rb[1:4]
        if ra[2] or ra[3]:
            break


def test_render_rgb_array_matches_the_observation():
    env = gym.make("touchline/RoomFlag-v0", render_mode="rgb_array")
    observation, _ = env.reset(seed=0)
    image = env.render()
    assert image.shape == (90, 120, 3) and np.array_equal(image[:, :, 0], observation)


def test_grid_size_keyword_and_reset_options():
    env = gym.make("touchline/Grid-v0", size=15)
    observation, info = env.reset(seed=0, options={"start": 5, "target": 6})
    assert info["cell"] == 5 and observation.shape == (84, 84)
    _, reward, terminated, _, info = env.step(3)
    assert (reward, terminated, info["cell"]) == (1.0, True, 6)
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"goal": 3})


@pytest.mark.parametrize("env_id", ["touchline/Grid5-v0", "touchline/RoomDisks-v0"])
def test_bad_actions_give_a_clear_error(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    for bad in (math.nan, 99, -3):
        with pytest.raises(ValueError, match="action"):
            env.step(bad)


def test_module_prefixed_make_imports_the_package():
    assert gym.make("teachers:touchline/RoomLine-v0").unwrapped.engine.max_frames == 5000
    assert sim.arenas.RoomEnv is type(gym.make("touchline/RoomLine-v0").unwrapped)


def test_one_module_registers_every_id():
    """A fresh interpreter: sim.arenas alone registers nothing; import teachers registers them all."""
    import subprocess
    import sys

    code = (
        "import gymnasium as gym, sim.arenas\n"
        "before = sorted(i for i in gym.registry if i.startswith('touchline/'))\n"
        "import teachers\n"
        "after = sorted(i for i in gym.registry if i.startswith('touchline/'))\n"
        "print(before, after)"
    )
    output = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert output.strip() == f"[] {sorted([*ENV_IDS, *teachers.envs.HFO_IDS])}"
