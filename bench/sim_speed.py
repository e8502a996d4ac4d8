"""Simulator speed: cycles per second on one core, every seat observed and acted for.

Prints ``name: value`` lines. Each figure is the best of ``--repeats`` runs (the machine is shared;
the best run is the least disturbed one). Run: ``python bench/sim_speed.py``.

``hfo_*``: the whole loop (every seat's observation, the teacher's and agent2d-like goalie's
decisions, the referee); ``engine_1v1`` (and ``_fullstate``): the same 1v1 trials with the
decisions recorded beforehand and played back, so the difference is what the policies cost;
``full_22_players``: 22 players observed and dashing; ``physics_only_1v1``: ``World.step`` alone.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import teachers
from sim.hfo import HFOConfig, HFOGame, Outcome, trial_seed
from sim.params import ServerParams
from sim.world import World


def hfo_rate(offense: int, defense: int, cycles: int) -> float:
    """Full loop: observations for every player, hand-coded policies' actions, referee."""
    config = HFOConfig(offense=offense, defense=defense)
    game = HFOGame(config)
    policies = (
        [teachers.make("teacher") for _ in range(offense)]
        + [teachers.make("goalie")]
        + [teachers.make("defender") for _ in range(defense - 1)]
    )
    done, trial = 0, 0
    started = time.perf_counter()
    while done < cycles:
        seed = trial_seed(1, trial)
        observations = game.reset(seed)
        for policy, spec in zip(policies, game.specs, strict=True):
            policy.reset(spec, seed)
        status = Outcome.IN_GAME
        while status == Outcome.IN_GAME and done < cycles:
            result = game.step([policy.act(o) for policy, o in zip(policies, observations, strict=True)])
            observations, status = result.observations, result.status
            done += 1
        trial += 1
    return done / (time.perf_counter() - started)


def engine_rate(cycles: int, fullstate: bool = False) -> float:
    """``hfo_1v1`` without the policies: the teacher's and the goalie's actions of the same trials,
    recorded first, played back through ``HFOGame.step`` (every seat observed, the referee
    judging): what the engine costs a cycle, apart from the decisions."""
    game = HFOGame(HFOConfig(offense=1, defense=1, fullstate=fullstate))
    policies = [teachers.make("teacher"), teachers.make("goalie")]
    recorded, done, trial = [], 0, 0
    while done < cycles:
        seed = trial_seed(1, trial)
        observations = game.reset(seed)
        for policy, spec in zip(policies, game.specs, strict=True):
            policy.reset(spec, seed)
        actions, status = [], Outcome.IN_GAME
        while status == Outcome.IN_GAME and done < cycles:
            actions.append([policy.act(o) for policy, o in zip(policies, observations, strict=True)])
            result = game.step(actions[-1])
            observations, status = result.observations, result.status
            done += 1
        recorded.append((seed, actions))
        trial += 1
    started = time.perf_counter()
    for seed, actions in recorded:
        game.reset(seed)
        for chosen in actions:
            game.step(chosen)
    return cycles / (time.perf_counter() - started)


def full_pitch_rate(cycles: int) -> float:
    """22 players on the whole pitch, all observed, all dashing: the 11 v 11 load."""
    game = HFOGame(HFOConfig(offense=11, defense=11, untouched_time=10**6, frames_per_trial=10**6))
    game.reset(1)
    rng = np.random.default_rng(0)
    world = game.world
    world.position[1:] = rng.uniform((-50, -30), (50, 30), size=(22, 2))
    started = time.perf_counter()
    for c in range(cycles):
        actions = [(0, 60.0, float((c * 7 + i * 13) % 360 - 180)) for i in range(22)]
        game.world.step(np.array(actions, dtype=float), game.rng)
        game.perception.update(world)
        game.perception.low_level(world)
    return cycles / (time.perf_counter() - started)


def physics_rate(cycles: int) -> float:
    """World.step alone (actuators and pymunk), 1v1, no observations or policies."""
    world = World(ServerParams(), 2, (False, True))
    world.set_state(np.array([10.0, 0.0]), np.zeros(2), np.array([[9.0, 0.0], [50.0, 0.0]]), [0.0, 180.0])
    commands = np.array([[0, 100.0, 0.0], [0, 50.0, 0.0]])
    rng = np.random.default_rng(0)
    started = time.perf_counter()
    for c in range(cycles):
        if c % 100 == 0:
            world.set_state(np.array([10.0, 0.0]), np.zeros(2), np.array([[9.0, 0.0], [50.0, 0.0]]), [0.0, 180.0])
        world.step(commands, rng)
    return cycles / (time.perf_counter() - started)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--cycles", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    hfo_rate(1, 1, 200)  # compile the numba kernels before timing
    full_pitch_rate(10)
    cases = {
        "hfo_1v1_cycles_per_s": lambda: hfo_rate(1, 1, args.cycles),
        "hfo_2v2_cycles_per_s": lambda: hfo_rate(2, 2, args.cycles // 2),
        "hfo_4v4_cycles_per_s": lambda: hfo_rate(4, 4, args.cycles // 4),
        "engine_1v1_cycles_per_s": lambda: engine_rate(args.cycles),
        "engine_1v1_fullstate_cycles_per_s": lambda: engine_rate(args.cycles, fullstate=True),
        "full_22_players_cycles_per_s": lambda: full_pitch_rate(args.cycles // 8),
        "physics_only_1v1_cycles_per_s": lambda: physics_rate(args.cycles),
    }
    for name, case in cases.items():
        rates = [case() for _ in range(args.repeats)]
        print(f"{name}: {max(rates):.0f}  (runs: {', '.join(f'{r:.0f}' for r in rates)})")


if __name__ == "__main__":
    main()
