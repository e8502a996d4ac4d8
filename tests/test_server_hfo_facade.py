"""The HFO facade (``agents.client.HFOEnvironment``): an agent written against HFO's Python API,
with HFO's action numbers, plays a served seat exactly as the same commands played in-process."""

from __future__ import annotations

import threading

import numpy as np
from server_support import free_endpoint

import teachers
from agents.client import (
    CATCH,
    DASH,
    GOAL,
    HFO_NOOP,
    IN_GAME,
    KICK,
    SERVER_DOWN,
    TACKLE,
    TURN,
    HFOEnvironment,
)
from sim.actions import NOOP, Action, ActionType, Catch, Tackle, Turn
from sim.hfo import HFOConfig, Outcome, run_trials
from sim.policy import Policy
from sim.server import MatchServer, ServeOptions

#: one command per cycle, round and round: ours, and the same command as an HFO agent calls ``act``
SCRIPT = [
    (Action(ActionType.DASH, 80.0, 0.0), (DASH, 80.0, 0.0)),
    (Action(ActionType.DASH, 60.0, 35.0), (DASH, 60.0, 35.0)),
    (Turn(40.0), (TURN, 40.0)),
    (Action(ActionType.KICK, 90.0, -20.0), (KICK, 90.0, -20.0)),
    (Action(ActionType.DASH, 100.0, -10.0), (DASH, 100.0, -10.0)),
    (Tackle(15.0), (TACKLE, 15.0)),
    (Catch(), (CATCH,)),
    (NOOP, (HFO_NOOP,)),
]


class Scripted(Policy):
    def reset(self, spec=None, seed=None) -> None:
        self.cycle = 0

    def act(self, observation):
        action = SCRIPT[self.cycle % len(SCRIPT)][0]
        self.cycle += 1
        return action


def ported_agent(endpoint: str, statuses: list, sizes: set) -> None:
    """An HFO agent's main loop, as HFO's examples write it."""
    env = HFOEnvironment(connect=[endpoint], wait_s=30)
    env.connectToServer(team_name="base_left")
    try:
        status = IN_GAME
        while status != SERVER_DOWN:
            cycle = 0
            status = IN_GAME
            while status == IN_GAME:
                sizes.add(env.getState().shape)
                kind, *params = SCRIPT[cycle % len(SCRIPT)][1]
                env.act(kind, *params)
                status = env.step()
                cycle += 1
            statuses.append(env.statusToString(status))
    finally:
        env.close()


def test_hfo_action_numbers_and_statuses_are_hfos():
    assert (DASH, TURN, TACKLE, KICK, CATCH, HFO_NOOP) == (0, 1, 2, 3, 12, 13)
    assert (IN_GAME, GOAL, SERVER_DOWN) == (0, 1, 5)


def test_an_agent_on_the_hfo_facade_plays_as_its_commands_do_in_process():
    config = HFOConfig(trials=3, seed=4, frames_per_trial=120)
    endpoint = free_endpoint()
    statuses: list[str] = []
    sizes: set = set()
    agent = threading.Thread(target=ported_agent, args=(endpoint, statuses, sizes), daemon=True)
    options = ServeOptions(listen=(endpoint,), deadline_ms=30_000)
    with MatchServer(config, [None, teachers.make("goalie")], options=options, record_trajectories=True) as server:
        agent.start()
        served = server.run()
    agent.join(30)
    assert not agent.is_alive()
    expected = run_trials(config, [Scripted(), teachers.make("goalie")], record_trajectories=True)
    assert [record.summary() for record in served] == [record.summary() for record in expected]
    for got, want in zip(served, expected, strict=True):
        for key, array in want.trajectory.items():
            np.testing.assert_array_equal(got.trajectory[key], array, err_msg=key)
    # every trial's status as HFO names it, then SERVER_DOWN once the match is over
    assert statuses == [Outcome(record.outcome).name for record in expected] + ["SERVER_DOWN"]
    assert sizes == {(server.session.game.specs[0].observation_size,)}
