"""The documented way to train Stable-Baselines3 on a room id (docs/NAVIGATION.md, "With Stable-Baselines3")."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import FrameStackObservation

import teachers  # noqa: F401  (registers the touchline ids)

sb3 = pytest.importorskip("stable_baselines3")


def test_ppo_cnn_policy_trains_on_a_room_with_a_channel_axis():
    from stable_baselines3 import PPO
    from stable_baselines3.common.preprocessing import is_image_space

    # a room frame is (90, 120) with no channel axis, which CnnPolicy needs: FrameStackObservation adds
    # one, channels first (the last frame alone, or the last 4 for motion)
    for stack in (1, 4):
        space = FrameStackObservation(gym.make("touchline/RoomFlag-v0"), stack).observation_space
        assert space.shape == (stack, 90, 120) and space.dtype == np.uint8 and is_image_space(space)
    env = FrameStackObservation(gym.make("touchline/RoomFlag-v0", max_frames=20), 4)
    model = PPO("CnnPolicy", env, n_steps=16, batch_size=16, n_epochs=1, seed=0, device="cpu")
    model.learn(32)
    frame, _ = env.reset(seed=3)
    action, _ = model.predict(frame, deterministic=True)
    assert env.action_space.contains(int(action))
