"""Long runs keep no memory per trial: each trial's pymunk space is freed when the next replaces it
(by reference counting, without waiting for the garbage collector), and the pymunk.batch buffers,
whose C arrays are never freed, are made once per world (bench/soak.py measures the RSS;
docs/ENVS.md, "Memory over long runs")."""

import gc
import weakref

import teachers
from sim.hfo import HFOConfig, HFOGame
from sim.trial import TrialLoop


def test_a_replaced_space_is_freed_at_once_and_the_buffers_are_made_once():
    loop = TrialLoop(HFOGame(HFOConfig(trials=20, seed=4, frames_per_trial=5)))
    policies = [teachers.make("teacher"), teachers.make("goalie")]
    world = loop.game.world
    buffers = (world._io_batch, world._ids)
    spaces = []
    gc.collect()
    gc.disable()  # what is freed here is freed by reference counting alone
    try:
        for trial in range(20):
            loop.begin(trial, run_seed=4)
            for index, policy in enumerate(policies):
                loop.reset_policy(policy, index)
            spaces.append(weakref.ref(world.space))
            while True:
                result = loop.step([loop.act(p, o) for p, o in zip(policies, loop.observations, strict=True)])
                if result.status.name != "IN_GAME":
                    break
        alive = [ref for ref in spaces[:-1] if ref() is not None]
    finally:
        gc.enable()
    assert not alive, f"{len(alive)} of 19 replaced spaces still alive"
    assert (world._io_batch, world._ids) == buffers  # the same buffers for every trial
