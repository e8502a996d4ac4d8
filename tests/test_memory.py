"""Long runs keep no memory per trial: a world makes its pymunk space and the pymunk.batch buffers
(whose C arrays are never freed) once and reuses them for every trial, and what the space finds
does not depend on the trials before (bench/soak.py measures the RSS; docs/ENVS.md, "Memory over
long runs")."""

import numpy as np

import teachers
from sim.hfo import HFOConfig, HFOGame, run_trials
from sim.trial import TrialLoop


def _lineup():
    return [teachers.make("teacher"), teachers.make("teacher"), teachers.make("goalie"), teachers.make("defender")]


def test_one_space_and_one_set_of_buffers_serve_every_trial():
    loop = TrialLoop(HFOGame(HFOConfig(offense=2, defense=2, trials=10, seed=4, frames_per_trial=20)))
    world = loop.game.world
    made = (world.space, world._io_batch, world._ids)
    policies = _lineup()
    passes = 0
    for trial in range(10):
        loop.begin(trial, run_seed=4)
        loop.reset_policies(policies)
        while (
            loop.step([loop.act(p, o) for p, o in zip(policies, loop.observations, strict=True)]).status.name
            == "IN_GAME"
        ):
            passes += world.collision_passes
    assert (world.space, world._io_batch, world._ids) == made
    assert passes > 0  # the space had overlaps to find


def test_a_trial_after_others_plays_as_it_does_alone_in_a_fresh_world():
    """The reused space carries nothing from one trial into the next: trials with collisions
    played after others give the same trajectories as each played first in a new world."""
    config = HFOConfig(offense=2, defense=2, trials=8, seed=6, frames_per_trial=80)
    in_a_row = run_trials(config, _lineup(), record_trajectories=True)
    for record in in_a_row[-3:]:
        alone = run_trials(config, _lineup(), first_trial=record.trial, trials=1, record_trajectories=True)[0]
        assert alone.summary() == record.summary()
        for key, array in record.trajectory.items():
            np.testing.assert_array_equal(alone.trajectory[key], array, err_msg=key)
