"""HFO's high-level actions (sim.highlevel): each behaviour does what HFO's does from set positions,
high-level policies play wherever policies play, and bad actions are refused by name."""

import math

import numpy as np
import pytest
from scenarios import place, scenario

import teachers
from sim import features as F
from sim import hfo_v0
from sim.actions import NOOP, ActionType
from sim.hfo import HFOConfig, Outcome, run_trials
from sim.highlevel import (
    CATCH,
    DEFEND_GOAL,
    DRIBBLE,
    GO_TO_BALL,
    HIGH_NOOP,
    MOVE,
    REDUCE_ANGLE_TO_GOAL,
    SHOOT,
    Controller,
    HighLevelPolicy,
    HighLevelType,
    as_high_level,
    believed_players,
    discrete_actions,
    mark,
    pass_to,
)
from sim.perception import NECK_STILL
from teachers.highlevel import RandomHighLevel, ScriptedHighLevel, UniformHighLevel


def _play(game, plans, cycles):
    """Play ``plans`` (one high-level action per seat, or None for NOOP) for up to ``cycles``; returns
    the ball's and players' positions after every cycle and the final status."""
    controllers = [Controller(spec) for spec in game.specs]
    balls, players, status = [], [], Outcome.IN_GAME
    for _ in range(cycles):
        observations = game.perception.low_level(game.world)
        actions = [
            controller.command(plan or HIGH_NOOP, observation, believed_players(game.perception, seat))
            for seat, (controller, plan, observation) in enumerate(zip(controllers, plans, observations, strict=True))
        ]
        status = game.step(actions).status
        balls.append(game.world.position[0].copy())
        players.append(game.world.position[1:].copy())
        if status != Outcome.IN_GAME:
            break
    return np.array(balls), np.array(players), status


def test_shoot_scores_into_an_empty_goal_from_the_edge_of_the_box():
    game = scenario(1, 0)
    place(game, ball=(36.0, 6.0), players=[(35.5, 6.0)], angles=[-90.0])
    _, _, status = _play(game, [SHOOT], 20)
    assert status == Outcome.GOAL


def test_shoot_aims_at_the_side_the_goalie_leaves_open():
    for goalie_y, side in ((4.0, -1.0), (-4.0, 1.0)):
        game = scenario(1, 1)
        place(game, ball=(38.0, 0.0), players=[(37.5, 0.0), (51.5, goalie_y)], angles=[0.0, 180.0])
        balls, _, _ = _play(game, [SHOOT, None], 1)
        velocity = game.world.velocity[0]
        assert velocity[0] > 2.0 and np.sign(velocity[1]) == side  # towards the goal, away from the goalie


def test_shoot_without_the_ball_does_nothing():
    game = scenario(1, 0)
    place(game, ball=(20.0, 0.0), players=[(10.0, 0.0)])
    observation = game.perception.low_level(game.world)[0]
    assert Controller(game.specs[0]).command(SHOOT, observation).type == ActionType.NOOP


def test_dribble_carries_the_ball_towards_the_goal_and_keeps_it_close():
    game = scenario(1, 1)
    place(game, ball=(0.5, 0.0), players=[(0.0, 0.0), (52.0, 0.0)], angles=[0.0, 180.0])
    balls, players, status = _play(game, [DRIBBLE, None], 30)
    assert status == Outcome.IN_GAME
    assert balls[-1][0] > 12.0  # about 0.5 m a cycle towards the goal
    gaps = np.hypot(*(balls - players[:, 0]).T)
    assert gaps.max() < 3.0  # never kicked away
    assert (gaps < 1.085).mean() > 0.3  # kickable again every few cycles


def test_dribble_shoots_when_a_shot_is_open():
    game = scenario(1, 0)
    place(game, ball=(33.0, 0.0), players=[(32.5, 0.0)])
    _, _, status = _play(game, [DRIBBLE], 15)
    assert status == Outcome.GOAL  # doPreprocess's doShoot: within 30 m and a course the goalie misses


def test_pass_reaches_the_teammate_in_2v1():
    game = scenario(2, 1)
    place(game, ball=(20.5, 0.0), players=[(20.0, 0.0), (30.0, 8.0), (52.0, 0.0)], angles=[0.0, 180.0, 180.0])
    controllers = [Controller(spec) for spec in game.specs]
    reached = False
    for cycle in range(25):
        observations = game.perception.low_level(game.world)
        plans = [pass_to(2) if cycle == 0 else HIGH_NOOP, HIGH_NOOP, HIGH_NOOP]
        actions = [c.command(p, o) for c, p, o in zip(controllers, plans, observations, strict=True)]
        game.step(actions)
        if game.world.kickable()[1]:
            reached = True
            break
    assert reached


def test_pass_to_an_unseen_or_self_teammate():
    game = scenario(2, 0)
    spec = game.specs[0]
    with pytest.raises(ValueError, match="teammate's uniform number"):
        as_high_level(pass_to(1), spec)
    assert as_high_level(pass_to(2), spec) == (HighLevelType.PASS, 2)


def test_move_intercepts_a_rolling_ball():
    game = scenario(1, 0)
    place(game, ball=(20.0, 10.0), players=[(15.0, 0.0)], ball_velocity=(0.0, -1.0))
    controller = Controller(game.specs[0])
    for _ in range(20):
        if game.world.kickable()[0]:
            break
        game.step([controller.command(MOVE, game.perception.low_level(game.world)[0])])
    assert game.world.kickable()[0]


def test_move_without_a_valid_ball_goes_where_the_ball_was_last_believed():
    """HFO's MOVE is Bhv_BasicMove whatever the ball's validity: with no valid ball librcsc's
    intercept table is empty, so it intercepts, and Body_Intercept2009 goes to the last believed
    ball (2 m); Neck_OffensiveInterceptNeck gives no neck command until the agent has played
    DRIBBLE (its action-chain graph), then asks for a normal view, or wide when the ball is behind."""
    game = scenario(1, 0)
    place(game, ball=(0.0, 0.0), players=[(-10.0, 0.0)])
    observation = game.perception.low_level(game.world)[0].copy()
    observation[F.BALL_POSITION_VALID] = -1.0  # the vector has no ball
    controller = Controller(game.specs[0])
    assert controller.command(MOVE, observation) == NOOP  # never seen: nothing to go by
    ahead, behind = (np.array([10.0, 0.0]), 12), (np.array([-30.0, 0.0]), 12)
    command = controller.command(MOVE, observation, None, ahead)
    assert command.type == ActionType.DASH and abs(command.direction) < 1.0
    assert controller.look == (-1, int(NECK_STILL))  # no DRIBBLE yet: the neck stays
    controller.command(DRIBBLE, observation)
    controller.command(MOVE, observation, None, ahead)
    assert controller.look == (1, -1)  # normal view, the neck scanning
    assert controller.command(MOVE, observation, None, behind).type == ActionType.TURN
    assert controller.look == (2, -1)  # the ball behind: wide
    there = (np.array([-9.0, 0.5]), 1000)  # within 2 m (a forgotten ghost: its count 1000)
    assert controller.command(MOVE, observation, None, there) == NOOP
    # with the ball valid in the vector the last position plays no part
    valid = game.perception.low_level(game.world)[0]
    assert controller.command(MOVE, valid, None, behind) == controller.command(MOVE, valid)


def test_go_to_ball_closes_the_distance():
    game = scenario(1, 1)
    place(game, ball=(30.0, 10.0), players=[(10.0, 0.0), (48.0, 0.0)], angles=[0.0, 180.0])
    _, players, _ = _play(game, [None, GO_TO_BALL], 15)
    before = math.hypot(48.0 - 30.0, 0.0 - 10.0)
    after = float(np.hypot(*(players[-1][1] - (30.0, 10.0))))
    assert after < before - 8.0


def _distance_to_segment(point, a, b):
    a, b, point = np.asarray(a), np.asarray(b), np.asarray(point)
    t = np.clip((point - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
    return float(np.hypot(*(point - (a + t * (b - a))))), t


def test_reduce_angle_to_goal_puts_the_defender_between_ball_and_goal():
    game = scenario(1, 2)
    place(game, ball=(30.0, 10.0), players=[(29.0, 10.0), (52.0, 0.0), (45.0, -15.0)], angles=[180.0, 180.0, 180.0])
    _, players, _ = _play(game, [None, None, REDUCE_ANGLE_TO_GOAL], 40)
    gap, along = _distance_to_segment(players[-1][2], (30.0, 10.0), (52.5, 0.0))
    assert gap < 1.5 and 0.0 < along < 0.5  # on the ball's line to the goal, nearer the ball


def test_defend_goal_holds_the_line_in_front_of_the_goal():
    game = scenario(1, 2)
    place(game, ball=(30.0, -10.0), players=[(25.0, -10.0), (52.0, 0.0), (35.0, 10.0)], angles=[0.0, 180.0, 180.0])
    _, players, _ = _play(game, [None, None, DEFEND_GOAL], 40)
    x, y = players[-1][2]
    assert abs(x - (52.5 - 5.5)) < 0.6 and -7.0 < y < 0.0  # on the goal-area line, on the ball's side


def test_mark_player_stands_by_the_marked_offense_player():
    game = scenario(2, 2)
    place(
        game,
        ball=(30.0, 0.0),
        players=[(29.5, 0.0), (38.0, 12.0), (52.0, 0.0), (42.0, -10.0)],
        angles=[0.0, 0.0, 180.0, 180.0],
    )
    _, players, _ = _play(game, [None, None, None, mark(2)], 40)
    target = np.array([38.0, 12.0]) + 0.1 * (np.array([29.5, 0.0]) - (38.0, 12.0))
    assert float(np.hypot(*(players[-1][3] - target))) < 1.0


def test_catch_ends_the_trial_for_the_goalie():
    game = scenario(1, 1)
    place(game, ball=(51.0, 0.5), players=[(40.0, 0.0), (52.0, 0.0)], angles=[0.0, 180.0])
    _, _, status = _play(game, [None, CATCH], 3)
    assert status == Outcome.CAPTURED_BY_DEFENSE


def test_discrete_sets_flatten_pass_and_mark_per_player():
    specs = HFOConfig(offense=3, defense=2).seat_specs()
    assert discrete_actions(specs[1]) == [MOVE, SHOOT, DRIBBLE, HIGH_NOOP, pass_to(1), pass_to(3)]
    defense = discrete_actions(specs[3])
    assert len(defense) == 7 + 3 and defense[-3:] == [mark(1), mark(2), mark(3)]
    assert len({len(discrete_actions(s)) for s in specs[:3]}) == 1


@pytest.mark.parametrize(
    "action, message",
    [
        (SHOOT, "defense high-level actions are"),
        ((99,), "got type 99"),
        ("shoot", "high-level action is"),
        (mark(3), "opponent's uniform number 1..1"),
    ],
)
def test_bad_high_level_actions_are_refused_by_name(action, message):
    spec = HFOConfig(offense=1, defense=1).seat_specs()[1]
    with pytest.raises(ValueError, match=message):
        as_high_level(action, spec)


def test_high_level_policies_play_in_run_trials():
    config = HFOConfig(trials=4, seed=3)
    scripted = run_trials(config, [ScriptedHighLevel(), teachers.make("simple_goalie")])
    assert sum(r.outcome == Outcome.GOAL for r in scripted) >= 2  # it scores past the simple keeper
    assert all(r.invalid_actions == 0 for r in scripted)
    again = run_trials(config, [ScriptedHighLevel(), teachers.make("simple_goalie")])
    assert [(r.outcome, r.cycles) for r in again] == [(r.outcome, r.cycles) for r in scripted]
    for policy in (RandomHighLevel(), UniformHighLevel()):
        records = run_trials(config.replace(trials=2, frames_per_trial=150), [policy, teachers.make("goalie")])
        assert all(r.invalid_actions == 0 for r in records)


def test_a_high_level_policy_refuses_the_high_level_features():
    spec = HFOConfig(features="high").seat_specs()[0]
    with pytest.raises(ValueError, match="low-level features"):
        ScriptedHighLevel().reset(spec, seed=0)


class _MarkSecondAttacker(HighLevelPolicy):
    def decide(self, observation):
        return mark(2)


def test_a_defenders_high_level_policy_plays_the_same_in_run_trials_and_the_env():
    """A defender's MARK_PLAYER needs the attackers, which its low-level vector does not list: the
    game plays it from what the defender believes of them, the same in ``run_trials`` (a
    ``HighLevelPolicy`` in the seat) as in the PettingZoo env (its index from the agent), so the two
    paths give the same trials, and the marker moves with the marked attacker."""
    config = HFOConfig(offense=2, defense=2, trials=4, seed=5, frames_per_trial=60)
    lineup = [teachers.make("teacher"), teachers.make("teacher"), teachers.make("goalie"), _MarkSecondAttacker()]
    local = run_trials(config, lineup, record_trajectories=True)
    env = hfo_v0.parallel_env(offense_agents=2, defense_agents=2, action_set="high", frames_per_trial=60)
    marker = env.possible_agents[3]
    index = env.high_level_actions[marker].index(mark(2))
    for record in local:
        observations, _ = env.reset(seed=config.seed) if record.trial == 0 else env.reset()
        for seat, policy in enumerate(lineup[:3]):
            env.loop.reset_policy(policy, seat)
        players = [env.game.world.position[1:].copy()]
        while env.agents:
            actions = {
                agent: lineup[seat].act(env.loop.observations[seat]) for seat, agent in enumerate(env.agents[:3])
            }
            actions[marker] = index
            env.step(actions)
            players.append(env.game.world.position[1:].copy())
        np.testing.assert_array_equal(np.array(players), record.trajectory["players"])
    assert all(record.invalid_actions == 0 for record in local)
    moved = [np.hypot(*(r.trajectory["players"][-1, 3] - r.trajectory["players"][0, 3])) for r in local]
    assert max(moved) > 3.0  # it followed an attacker it cannot see in its vector


def test_an_action_of_the_other_teams_set_plays_noop_and_the_env_says_why():
    env = hfo_v0.parallel_env(action_set="high")
    env.reset(seed=1)
    offense, goalie = env.possible_agents
    _, _, _, _, infos = env.step({offense: HIGH_NOOP, goalie: SHOOT})
    assert infos[goalie]["invalid_action"].startswith("defense high-level actions are MOVE 8")
    assert env.game.invalid_actions == [0, 1] and env.game.last_commands[1][0] == ActionType.NOOP
