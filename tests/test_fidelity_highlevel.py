"""HFO's SHOOT against Touchline's on a recorded run of the real HFO (tests/golden/highlevel/shoot_1v1.npz,
``python -m sim.reference.record_shots``): the scripted high-level policy against Touchline's
goalie, ``--fullstate``, 80 trials. Touchline's world is put into each recorded state in order and
its controller plays the policy's decision there; where the decision is SHOOT, its kick is
compared with the one HFO's agent2d code sent (docs/FIDELITY.md, "High-level actions")."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scenarios import scenario

from sim.actions import ActionType
from sim.highlevel import SHOOT, STALE_SHOT, Controller
from teachers.highlevel import ScriptedHighLevel

GOLDEN = Path(__file__).parent / "golden" / "highlevel" / "shoot_1v1.npz"


def _replay() -> tuple[int, int, int, int, int]:
    """Over the recorded shows in order: (SHOOT kicks compared, the same kick within 1 power and 1
    degree, with the stale course carried from trial to trial as HFO's agent process keeps it;
    the same kick from a controller that starts afresh at every show, as a trial with only its own
    history would; first kicks of a shot compared, the same of them afresh). Shows before the
    first course HFO's agent could have found are left out: its stale course is zeros there."""
    data = np.load(GOLDEN)
    game = scenario(1, 1)
    spec = game.specs[0]
    carried, policy = Controller(spec), ScriptedHighLevel()
    policy.reset(spec, seed=0)
    compared = same = fresh_same = firsts = fresh_firsts = 0
    previous_kick = -10
    for cycle, ball, players, command in zip(
        data["cycles"], data["ball"], data["players"], data["commands"], strict=True
    ):
        game.world.set_state(ball[:2], ball[2:], players[:, :2], players[:, 4], players[:, 2:4])
        game.perception.reset()
        game.perception.update(game.world)
        observation = game.perception.low_level(game.world)[0]
        known = carried._stale is not STALE_SHOT
        decision = policy.decide(observation)
        mine = carried.command(decision, observation)
        first = previous_kick != cycle - 1
        if command[0] == 1.0:
            previous_kick = cycle
        if decision != SHOOT or command[0] != 1.0 or not known:
            continue
        fresh = Controller(spec).command(decision, observation)
        compared += 1
        firsts += first
        for kick, counted in ((mine, "carried"), (fresh, "fresh")):
            turn = (kick.direction - command[2] + 180.0) % 360.0 - 180.0
            hit = kick.type == ActionType.KICK and abs(kick.power - command[1]) < 1.0 and abs(turn) < 1.0
            if counted == "carried":
                same += hit
            else:
                fresh_same += hit
                fresh_firsts += hit and first
    return compared, same, fresh_same, firsts, fresh_firsts


def test_shoot_sends_the_kick_hfos_agent_sent_in_the_same_state():
    """Measured at this commit: 164 of 204 kicks the same (80.4%); before ShootGenerator's goalie
    check was rewritten line by line (seen_dist_noise, estimate_min_reach_cycle, the back dash
    and turn margin of predict_player_turn_cycle) 54.6% (with the carried course too; a one-off
    script at ec6e57f over the states after the run's first trial). A controller without the
    stale course of earlier trials sends 112 (54.9%; 45 of the 78 first kicks of a shot; it
    starts from STALE_SHOT): when the goalie blocks every course, HFO kicks one it found trials
    before."""
    compared, same, fresh_same, firsts, fresh_firsts = _replay()
    assert compared > 150
    assert same / compared >= 0.78, f"{same} of {compared} kicks as HFO's"
    assert fresh_same / compared < same / compared - 0.1, (fresh_same, same, compared, firsts, fresh_firsts)
