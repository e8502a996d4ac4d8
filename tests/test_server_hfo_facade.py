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
    DRIBBLE,
    GOAL,
    HFO_NOOP,
    IN_GAME,
    INTERCEPT,
    KICK,
    KICK_TO,
    MARK_PLAYER,
    MOVE,
    PASS,
    REDUCE_ANGLE_TO_GOAL,
    REORIENT,
    SERVER_DOWN,
    SHOOT,
    TACKLE,
    TURN,
    HFOEnvironment,
)
from sim import features as F
from sim.actions import NOOP, Action, ActionType, Catch, Tackle, Turn
from sim.hfo import HFOConfig, Outcome, run_trials
from sim.highlevel import HIGH_NOOP, HighLevelPolicy, MidLevelAction, MidLevelType, pass_to
from sim.highlevel import MOVE as MOVE_ACTION
from sim.policy import Policy
from sim.server import MatchServer, ServeOptions
from teachers.highlevel import ScriptedHighLevel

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


def _behaviour_agent(endpoint: str, decide, statuses: list, errors: list, action_set: str = "high") -> None:
    """An HFO agent on HFO's high- or mid-level actions: ``decide(state)`` gives HFO's action
    number and its parameters, as HFO's ``act`` takes them."""
    env = HFOEnvironment(connect=[endpoint], wait_s=30, action_set=action_set)
    env.connectToServer(team_name="base_left")
    try:
        status = IN_GAME
        while status != SERVER_DOWN:
            status = IN_GAME
            while status == IN_GAME:
                env.act(*decide(env.getState()))
                if env.last_error is not None:
                    errors.append(env.last_error)
                status = env.step()
            statuses.append(env.statusToString(status))
    finally:
        env.close()


def _serve(config, seats, agent) -> list:
    endpoint = free_endpoint()
    thread = threading.Thread(target=agent, args=(endpoint,), daemon=True)
    options = ServeOptions(listen=(endpoint,), deadline_ms=30_000)
    with MatchServer(config, seats, options=options, record_trajectories=True) as server:
        thread.start()
        served = server.run()
    thread.join(30)
    assert not thread.is_alive()
    assert server.agentless == {}  # the agent acted in every trial: nothing kept per trial for it
    return served


def _same_trials(served, expected) -> None:
    assert [record.summary() for record in served] == [record.summary() for record in expected]
    for got, want in zip(served, expected, strict=True):
        for key, array in want.trajectory.items():
            np.testing.assert_array_equal(got.trajectory[key], array, err_msg=key)


def test_a_high_level_hfo_agent_on_the_facade_plays_as_the_same_decisions_in_process():
    """SHOOT near the goal, DRIBBLE farther out, MOVE without the ball, sent as HFO's numbers
    (``env.act(SHOOT)``): the trials of ``teachers.highlevel.ScriptedHighLevel`` in-process."""
    config = HFOConfig(trials=3, seed=5, frames_per_trial=150)
    decider = ScriptedHighLevel()
    decider.reset(config.seat_specs()[0])
    statuses: list[str] = []
    errors: list[str] = []

    def decide(state):
        return (int(decider.decide(state).type),)

    served = _serve(config, [None, teachers.make("goalie")], lambda e: _behaviour_agent(e, decide, statuses, errors))
    expected = run_trials(config, [ScriptedHighLevel(), teachers.make("goalie")], record_trajectories=True)
    _same_trials(served, expected)
    assert not errors and statuses[-1] == "SERVER_DOWN"
    assert (MOVE, SHOOT, PASS, DRIBBLE, REDUCE_ANGLE_TO_GOAL, MARK_PLAYER, REORIENT) == (8, 9, 10, 11, 15, 16, 19)


class _PassToSecond(HighLevelPolicy):
    """PASS to offense player 2 with the ball, MOVE without; NOOP at the run's first decision (where
    the facade's agent asks for a teammate who is not there)."""

    decisions = 0

    def decide(self, observation):
        _PassToSecond.decisions += 1
        if _PassToSecond.decisions == 1:
            return HIGH_NOOP
        return pass_to(2) if observation[F.KICKABLE] > 0 else MOVE_ACTION


def test_pass_takes_hfos_uniform_number_and_a_wrong_one_is_refused_by_name():
    """``env.act(PASS, 11)`` passes to the teammate HFO numbers 11 (Touchline's offense player 2 in
    a 2-player offense), as ``pass_to(2)`` does in-process; a number no teammate wears plays NOOP
    and ``last_error`` names the numbers there are."""
    config = HFOConfig(offense=2, defense=1, trials=2, seed=3, frames_per_trial=60)
    mate = F.hfo_unums(2, 1)[0][1]
    statuses: list[str] = []
    errors: list[str] = []

    def decide(state):
        if not errors and not statuses:  # the first decision: a number no teammate wears
            return (PASS, 99)
        return (PASS, mate) if state[F.KICKABLE] > 0 else (MOVE,)

    lineup = [None, teachers.make("teacher"), teachers.make("goalie")]
    served = _serve(config, lineup, lambda e: _behaviour_agent(e, decide, statuses, errors))
    expected = run_trials(config, [_PassToSecond(), *lineup[1:]], record_trajectories=True)
    _same_trials(served, expected)
    assert errors == [f"PASS takes HFO's uniform number of one of [{mate}], got [99.0]"]


class _KickToGoal(Policy):
    """In-process, the mid-level decisions the ported agent below makes: INTERCEPT without the
    ball, KICK_TO the goal's centre at 2.5 m/cycle with it."""

    def act(self, observation):
        if observation[F.KICKABLE] > 0:
            return MidLevelAction(MidLevelType.KICK_TO, 1.0 / 1.1, 0.0, 2.5)
        return MidLevelAction(MidLevelType.INTERCEPT)


def test_a_mid_level_hfo_agent_on_the_facade_plays_as_the_same_decisions_in_process():
    config = HFOConfig(trials=3, seed=8, frames_per_trial=120)
    statuses: list[str] = []
    errors: list[str] = []

    def decide(state):
        return (KICK_TO, 1.0 / 1.1, 0.0, 2.5) if state[F.KICKABLE] > 0 else (INTERCEPT,)

    served = _serve(
        config, [None, teachers.make("goalie")], lambda e: _behaviour_agent(e, decide, statuses, errors, "mid")
    )
    expected = run_trials(config, [_KickToGoal(), teachers.make("goalie")], record_trajectories=True)
    _same_trials(served, expected)
    assert not errors and len(statuses) == config.trials + 1
    assert any(record.outcome != Outcome.OUT_OF_TIME for record in expected)  # it reached the ball
