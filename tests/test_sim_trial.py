"""The one trial loop: every path that plays HFO trials (the fast loop, match logs, batched rollouts
at any slot count, the match server, the Gymnasium env) gives the same trials bit for bit, broken
policies included, and the observers see what the loop played."""

from __future__ import annotations

import socket

import numpy as np
import pytest

import teachers
from agents.hfo.rollout import play
from sim import matchlog
from sim.actions import NOOP, Action
from sim.hfo import HFOConfig, HFOGame, run_trials
from sim.hfo_gym import HFOSingleAgentEnv
from sim.params import ServerParams
from sim.policy import Policy
from sim.server import MatchServer, ServeOptions
from sim.server.hfo_session import HFOSession
from sim.trial import CycleRecords, Observer, Trajectory, TrialLoop, trial_seed

CONFIG = HFOConfig(offense=2, defense=2, trials=6, seed=9)


class Clumsy(teachers.ThesisTeacher):
    """The thesis teacher, but every 7th cycle it raises and every 5th it kicks too hard: the
    trial rule plays a NOOP for the first and clips the second, counting both as invalid."""

    def reset(self, spec=None, seed=None):
        super().reset(spec, seed)
        self.cycle = 0

    def act(self, observation):
        self.cycle += 1
        if self.cycle % 7 == 0:
            raise RuntimeError("every seventh cycle")
        action = super().act(observation)
        return Action(action.type, 150.0, action.direction) if self.cycle % 5 == 0 else action


def line_up():
    return [Clumsy(), teachers.make("offense"), teachers.make("goalie"), teachers.make("defender")]


@pytest.fixture(scope="module")
def reference():
    records = run_trials(CONFIG, line_up(), record_trajectories=True)
    assert all(record.invalid_actions > 0 for record in records)  # the rule is exercised
    return records


def summaries(records):
    return [record.summary() for record in records]


def test_match_logs_play_the_fast_loops_trials(reference):
    logs = matchlog.play_trials(CONFIG, line_up(), range(CONFIG.trials))
    assert summaries(log.record for log in logs) == summaries(reference)
    for log, record in zip(logs, reference, strict=True):
        assert sum(log.invalid_actions) == record.invalid_actions and log.invalid_actions[0] > 0
        np.testing.assert_array_equal(log.arrays["actions"], record.trajectory["actions"])
        np.testing.assert_array_equal(log.arrays["ball"][:, :2], record.trajectory["ball"].astype(np.float32))
        stored, digest = matchlog.resimulate(CONFIG, ServerParams(), record.seed, log.arrays["actions"])
        assert (stored.outcome, stored.cycles, digest) == (record.outcome, record.cycles, log.state_digest)


@pytest.mark.parametrize("slots", [1, 3, 7])
def test_batched_rollouts_play_the_same_trials_at_any_slot_count(reference, slots):
    assert summaries(play(CONFIG, line_up(), slots=slots).records) == summaries(reference)


def _free_endpoint() -> str:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{probe.getsockname()[1]}"


def test_the_match_server_plays_the_same_trials_in_process(reference):
    cycles = []
    options = ServeOptions(listen=(_free_endpoint(),))
    with MatchServer(CONFIG, line_up(), options=options, record_trajectories=True, sink=cycles.append) as server:
        served = server.run()
    assert summaries(served) == summaries(reference)
    for record, expected in zip(served, reference, strict=True):
        for key, values in expected.trajectory.items():
            np.testing.assert_array_equal(record.trajectory[key], values, err_msg=key)
    # the sink's cycle records are the trajectories' frames after each cycle and the commands executed
    first = [cycle for cycle in cycles if cycle["trial"] == 0]
    assert [cycle["cycle"] for cycle in first] == list(range(1, reference[0].cycles + 1))
    np.testing.assert_array_equal(np.stack([c["actions"] for c in first]), reference[0].trajectory["actions"])
    np.testing.assert_array_equal(np.stack([c["ball"] for c in first]), reference[0].trajectory["ball"][1:])
    assert first[-1]["status"] == reference[0].outcome.name


def test_served_trials_are_logged_as_local_ones():
    """league.remote records served trials with the recorder play_trials uses: the same logs."""
    config = HFOConfig(trials=4, seed=6)
    recorder = matchlog.Recorder()
    session = HFOSession(config, observers=[recorder])
    line = [Clumsy(), teachers.make("goalie")]
    with MatchServer(session, line, options=ServeOptions(listen=(_free_endpoint(),)), keep_records=False) as server:
        server.first_trial = 2
        server.run(trials=2)
    local = matchlog.play_trials(config, [Clumsy(), teachers.make("goalie")], [2, 3])
    assert [log.record.summary() for log in recorder.logs] == [log.record.summary() for log in local]
    for served, played in zip(recorder.logs, local, strict=True):
        assert (served.invalid_actions, served.events, served.state_digest) == (
            played.invalid_actions,
            played.events,
            played.state_digest,
        )
        for name in matchlog.ARRAYS:
            np.testing.assert_array_equal(served.arrays[name], played.arrays[name], err_msg=name)


def test_the_gym_env_plays_the_same_trials(reference):
    """The env's own seat acts from the loop's float64 observation, as every seat of the fast loop
    does; the other seats are the env's, under the same rule."""
    mine, *others = line_up()
    env = HFOSingleAgentEnv(others, offense_agents=2, defense_agents=2)
    loop = env.parallel.loop
    for trial, expected in enumerate(reference):
        _, info = env.reset(seed=CONFIG.seed) if trial == 0 else env.reset()
        assert info["trial_seed"] == expected.seed == trial_seed(CONFIG.seed, trial)
        loop.reset_policy(mine, 0)
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(loop.act(mine, loop.observations[0]))
            done = terminated or truncated
        assert loop.game.record(trial, loop.seed).summary() == expected.summary()


def test_a_raising_policy_in_another_seat_of_the_gym_env_plays_noop():
    class Broken(teachers.Goalie):
        def act(self, observation):
            raise RuntimeError("no goalie today")

    class Idle(Policy):
        def act(self, observation):
            return NOOP

    env = HFOSingleAgentEnv([Broken()])
    env.reset(seed=3)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(NOOP)
        done = terminated or truncated
    game = env.parallel.game
    assert game.invalid_actions == [0, game.cycle]
    (expected,) = run_trials(HFOConfig(seed=3), [Idle(), Broken()], trials=1)
    assert game.record(0, env.parallel.loop.seed).summary() == expected.summary()
    assert expected.invalid_actions == expected.cycles


def test_observers_see_every_trial_cycle_and_end():
    class Counting(Observer):
        def __init__(self):
            self.calls = []

        def begin(self, loop):
            self.calls.append(("begin", loop.trial, loop.game.cycle))

        def cycle(self, loop, result):
            self.calls.append(("cycle", loop.trial, loop.game.cycle))

        def end(self, loop, record):
            self.calls.append(("end", record.trial, record.cycles))

    counting, cycles = Counting(), []
    records = run_trials(
        HFOConfig(trials=2, seed=4),
        [teachers.make("teacher"), teachers.make("goalie")],
        first_trial=5,
        observers=[counting, CycleRecords(cycles.append)],
    )
    expected = []
    for record in records:
        expected += [("begin", record.trial, 0)]
        expected += [("cycle", record.trial, c) for c in range(1, record.cycles + 1)]
        expected += [("end", record.trial, record.cycles)]
    assert counting.calls == expected
    assert [(c["trial"], c["cycle"]) for c in cycles] == [(t, c) for kind, t, c in expected if kind == "cycle"]
    assert cycles[-1]["status"] == records[-1].outcome.name and cycles[-1]["late"] == []


def test_a_line_up_that_does_not_fill_the_seats_is_refused():
    loop = TrialLoop(HFOGame(HFOConfig(offense=2, defense=1)), [Trajectory()])
    with pytest.raises(ValueError, match="2v1 needs 3 policies, got 2"):
        loop.play(0, [teachers.make("teacher"), teachers.make("goalie")])
    with pytest.raises(ValueError, match="1v1 needs 2 policies, got 1"):
        run_trials(HFOConfig(), [teachers.make("teacher")])
