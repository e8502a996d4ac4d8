"""Navigation arena speed: first-person frames per second (step plus a 120x90 render) and grid
steps per second, on one core. Prints ``name value`` lines.

    python bench/arena_speed.py [--frames 20000] [--grid-steps 200000]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from sim.arenas.grid import GridWorld
from sim.arenas.tasks import TASKS, RoomArena
from teachers.navigation import RoomTeacher


def firstperson_rate(task: str, frames: int, seed: int = 0) -> float:
    """Frames per second of step plus render (resets included) for one task.

    The oracle teacher chooses the actions, so that rounds last as long as real ones (a random
    policy leaves the line within a few frames and would time mostly resets); its decisions are
    not timed.
    """
    arena = RoomArena(task)
    teacher = RoomTeacher(arena)
    rng = np.random.default_rng(seed)
    arena.reset(rng)
    arena.observation()
    timed = 0.0
    for _ in range(frames):
        action = teacher.act(None)
        start = time.perf_counter()
        if arena.done:
            arena.reset(rng)
        else:
            arena.step(action)
        arena.observation()
        timed += time.perf_counter() - start
    return frames / timed


def grid_rate(steps: int, size: int = 30, seed: int = 0) -> float:
    world = GridWorld(size, max_steps=10**9)
    actions = np.random.default_rng(seed).integers(0, 4, size=steps)
    start = time.perf_counter()
    for action in actions:
        if world.done:
            world.reset()
        world.step(action)
        world.observation()
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=20_000, help="first-person frames per task")
    parser.add_argument("--grid-steps", type=int, default=200_000)
    args = parser.parse_args()
    try:  # one core, as the goal is stated
        import os

        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    except (AttributeError, OSError):
        pass
    rates = {task: firstperson_rate(task, args.frames) for task in TASKS}
    for task, rate in rates.items():
        print(f"firstperson_frames_per_s[{task}] {rate:.0f}")
    # The headline figure: the harmonic mean, i.e. frames/s over an equal mix of the four tasks.
    overall = len(rates) / sum(1.0 / r for r in rates.values())
    print(f"firstperson_frames_per_s {overall:.0f}")
    print(f"grid_steps_per_s {grid_rate(args.grid_steps):.0f}")


if __name__ == "__main__":
    main()
