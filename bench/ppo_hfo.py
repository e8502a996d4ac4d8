"""Stable-Baselines3 PPO on an HFO env (one offense player against the goalie, the default shaped
reward) for a time budget, then the learned policy (deterministic) and the uniform random policy on
the same evaluation trials: ``touchline/HFOBox-v0`` (HFO's low-level actions as a normalised Box) or,
with ``--env touchline/HFOHigh-v0``, HFO's high-level actions as a ``Discrete`` (MOVE, SHOOT,
DRIBBLE, NOOP), where HFO's high-level random agent (``teachers.highlevel.RandomHighLevel``: SHOOT or
DRIBBLE with the ball, MOVE without) is evaluated too.

    python bench/ppo_hfo.py --minutes 5 --episodes 200 [--cpu] [--env touchline/HFOHigh-v0] [--envs 2]

``--envs N`` steps N copies of the env in worker processes (SB3's ``SubprocVecEnv``), so that both
cores of a 2-core machine collect experience; its budget is wall-clock time (``--cpu`` would count
the learner's process only).

Prints the training steps and CPU seconds it got, and for each policy the goal rate, the other
outcomes and the mean shaped return per trial (docs/ENVS.md quotes runs).
"""

from __future__ import annotations

import argparse
import os
import time
from collections import Counter

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import SubprocVecEnv

import teachers  # noqa: F401 - registers the Gymnasium ids
from sim.hfo import OUTCOMES
from teachers.highlevel import RandomHighLevel

ENV_ID = "touchline/HFOBox-v0"
HIGH_ID = "touchline/HFOHigh-v0"


class Budget(BaseCallback):
    """Stops training when the budget is spent: wall-clock seconds, or this process's CPU seconds
    (a fair measure on a shared machine)."""

    def __init__(self, seconds: float, cpu: bool):
        super().__init__()
        self.clock = time.process_time if cpu else time.monotonic
        self.seconds, self.started = seconds, self.clock()

    def _on_step(self) -> bool:
        return self.clock() - self.started < self.seconds


def evaluate(env_id: str, act, episodes: int, seed: int, reset=None) -> tuple[Counter, float]:
    """``act(observation)`` over ``episodes`` trials from ``seed``; ``reset(env)`` at each trial's start."""
    env = gym.make(env_id)
    outcomes, returns = Counter(), []
    for episode in range(episodes):
        observation, _ = env.reset(seed=seed) if episode == 0 else env.reset()
        total, done = 0.0, False
        if reset is not None:
            reset(env)
        while not done:
            observation, reward, terminated, truncated, info = env.step(act(observation))
            total += reward
            done = terminated or truncated
        outcomes[info["outcome"]] += 1
        returns.append(total)
    return outcomes, float(np.mean(returns))


def hfo_random_agent(seed: int):
    """HFO's high-level random agent on the Discrete env: its ``decide`` as an index of the env's set."""
    agent = RandomHighLevel()
    trial = [0]

    def reset(env):
        game = env.unwrapped.parallel.game
        agent.reset(game.specs[0], seed=seed + trial[0])
        agent.choices = env.unwrapped.parallel.high_level_actions[env.unwrapped.me]
        trial[0] += 1

    return (lambda observation: agent.choices.index(agent.decide(observation))), reset


def line(name: str, outcomes: Counter, mean_return: float, episodes: int) -> str:
    rates = ", ".join(f"{o.name} {100.0 * outcomes[o.name] / episodes:.1f}%" for o in OUTCOMES)
    return f"{name:>10}: {rates}; mean shaped return {mean_return:+.2f}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=5.0, help="training budget")
    parser.add_argument("--cpu", action="store_true", help="count the budget in CPU time, not wall-clock time")
    parser.add_argument("--episodes", type=int, default=200, help="evaluation trials per policy")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=1, help="torch threads")
    parser.add_argument("--env", default=ENV_ID, choices=[ENV_ID, HIGH_ID], help="the env to train on")
    parser.add_argument("--envs", type=int, default=1, help="env copies in worker processes (SubprocVecEnv)")
    args = parser.parse_args(argv)
    if args.minutes <= 0 or args.episodes < 1 or args.threads < 1 or args.envs < 1:
        parser.error("--minutes must be > 0, --episodes, --threads and --envs >= 1")
    if args.envs > 1 and args.cpu:
        parser.error("--cpu counts the learner's process only: with --envs > 1 the budget is wall-clock time")
    torch.set_num_threads(args.threads)
    if args.envs > 1:
        env = make_vec_env(args.env, n_envs=args.envs, seed=args.seed, vec_env_cls=SubprocVecEnv)
    else:
        env = gym.make(args.env)
        env.reset(seed=args.seed)
    model = PPO("MlpPolicy", env, seed=args.seed, device="cpu", verbose=0)
    cpu, wall = time.process_time(), time.monotonic()
    model.learn(total_timesteps=10**9, callback=Budget(60.0 * args.minutes, args.cpu))
    print(
        f"PPO on {args.env}: {model.num_timesteps} steps in {time.monotonic() - wall:.0f} s wall, "
        f"{time.process_time() - cpu:.0f} s CPU (pid {os.getpid()}, {args.threads} torch thread(s), "
        f"{args.envs} env process(es))"
    )
    space = env.action_space
    space.seed(args.seed)
    evaluation_seed = args.seed + 10_000  # trials the learner never saw
    learned = evaluate(args.env, lambda o: model.predict(o, deterministic=True)[0], args.episodes, evaluation_seed)
    random = evaluate(args.env, lambda o: space.sample(), args.episodes, evaluation_seed)
    print(line("PPO", *learned, args.episodes))
    print(line("random", *random, args.episodes))
    env.close()
    if args.env == HIGH_ID:
        act, reset = hfo_random_agent(evaluation_seed)
        print(line("HFO random", *evaluate(args.env, act, args.episodes, evaluation_seed, reset), args.episodes))
    return 0


if __name__ == "__main__":  # the guard SubprocVecEnv's workers need
    raise SystemExit(main())
