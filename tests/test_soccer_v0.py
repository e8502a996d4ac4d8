"""sim.soccer_v0, full matches in PettingZoo: PettingZoo's API tests, a match to its end, the
observation's indices, the goal rewards, an opponent team, copies, seeding and the kick-off places."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest
from pettingzoo import AECEnv
from pettingzoo.test import api_test, parallel_api_test, state_test

from sim import soccer_v0
from sim.actions import Action, ActionType, Kick
from sim.match import LEFT, RIGHT, MatchRules, PlayMode
from sim.match_game import Move, play_match
from teachers.envs import soccer_env
from teachers.teams import FormationTeam

SHORT = MatchRules(half_time=100, nr_extra_halfs=0, kick_off_wait=10)


def test_api_test_passes_on_the_aec_env():
    env = soccer_v0.env(3, 2, rules=SHORT)
    assert isinstance(env, AECEnv)
    api_test(env, num_cycles=200)


def test_parallel_api_test_passes_11_v_11_and_with_the_box_actions():
    parallel_api_test(soccer_v0.parallel_env(rules=SHORT), num_cycles=60)
    parallel_api_test(soccer_v0.parallel_env(2, 3, rules=SHORT, action_set="low_box"), num_cycles=100)


def test_state_passes_the_state_test():
    state_test(soccer_v0.env(2, 2, rules=SHORT), soccer_v0.parallel_env(2, 2, rules=SHORT))
    with pytest.raises(RuntimeError, match="reset"):
        soccer_v0.parallel_env().state()


def test_a_short_match_plays_to_time_over_with_random_actions():
    env = soccer_v0.parallel_env(rules=SHORT)
    assert env.possible_agents[:2] == ["left_1", "left_2"] and env.possible_agents[-1] == "right_11"
    observations, infos = env.reset(seed=1)
    for agent in env.possible_agents:
        env.action_space(agent).seed(7)
    assert infos["left_1"]["play_mode"] == "before_kick_off" and infos["left_1"]["outcome"] == "IN_GAME"
    modes, returns, cycles = set(), dict.fromkeys(env.possible_agents, 0.0), 0
    while env.agents:
        observations, rewards, terminations, truncations, infos = env.step(
            {agent: env.action_space(agent).sample() for agent in env.agents}
        )
        cycles += 1
        for agent, observation in observations.items():
            assert env.observation_space(agent).contains(observation), agent
            returns[agent] += rewards[agent]
        modes.add(infos["left_1"]["play_mode"])
    assert all(terminations.values()) and not any(truncations.values())
    assert {"before_kick_off", "kick_off_l", "kick_off_r", "time_over"} <= modes
    assert infos["left_1"]["time"] == 200 and cycles > 200
    score = infos["left_1"]["score"]
    assert infos["right_1"]["score"] == score[::-1]
    assert returns["left_5"] == score[0] - score[1] == -returns["right_5"]
    expected = "WON" if score[0] > score[1] else "LOST" if score[0] < score[1] else "DRAWN"
    assert infos["left_1"]["outcome"] == expected and infos["left_1"]["is_success"] == (expected == "WON")
    assert env.state().shape == env.state_space.shape and env.state_space.contains(env.state())
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})


def test_the_observation_indices_mean_what_the_docs_say():
    env = soccer_v0.parallel_env(4, 3, rules=SHORT, fullstate=True, deterministic=True)
    env.reset(seed=0)
    game = env.game
    world = game.match.world
    game.match.change_mode(PlayMode.KICK_IN_R)
    world.position[0] = (10.0, 5.0)
    world.velocity[0] = (1.5, 0.0)
    world.position[1 + 2] = (0.0, -4.0)  # left_3
    world.body_angle[2] = 90.0
    world.position[1 + 1] = (-21.0, 6.8)  # left_2, a teammate
    world.position[1 + 4 + 2] = (30.0, 0.0)  # right_3
    game.perception.update(world)
    size = soccer_v0.observation_size(4, 3)
    assert env.observation_spaces["left_3"].shape == env.observation_spaces["right_1"].shape == (size,) == (42,)
    left = soccer_v0.observe(game.views(LEFT)[2], 4, 3, SHORT.normal_time, env.params)
    assert left[soccer_v0.SELF_X] == 0.0 and left[soccer_v0.SELF_Y] == pytest.approx(-4 / 34)
    assert left[soccer_v0.BODY_SIN] == pytest.approx(1.0) and left[soccer_v0.BODY_COS] == pytest.approx(0.0, abs=1e-6)
    assert left[soccer_v0.BALL_VALID] == 1.0
    assert left[soccer_v0.BALL_X] == pytest.approx(10 / 105) and left[soccer_v0.BALL_Y] == pytest.approx(9 / 68)
    assert left[soccer_v0.BALL_VX] == pytest.approx(0.5) and left[soccer_v0.KICKABLE] == 0.0
    assert left[soccer_v0.MODE_STOPPED : soccer_v0.MODE_PLAY_ON + 1].tolist() == [0, 0, 1, 0]  # their kick-in
    assert left[soccer_v0.TIME_LEFT] == 1.0 and left[soccer_v0.IS_GOALIE] == 0.0
    mate = soccer_v0.FIXED + soccer_v0.SLOT * 1  # team index 1: left_2
    assert left[mate : mate + 3] == pytest.approx([1.0, -21 / 105, 10.8 / 68])
    own = soccer_v0.FIXED + soccer_v0.SLOT * 2
    assert left[own : own + 3].tolist() == [0.0, 0.0, 0.0]  # its own slot
    rival = soccer_v0.FIXED + soccer_v0.SLOT * (4 + 2)  # the other team's index 2: right_3
    assert left[rival : rival + 3] == pytest.approx([1.0, 30 / 105, 4 / 68])
    right = soccer_v0.observe(game.views(RIGHT)[2], 3, 4, SHORT.normal_time, env.params)
    assert right[soccer_v0.SELF_X] == pytest.approx(-30 / 52.5)  # its own frame: its goal at x = -52.5
    assert right[soccer_v0.MODE_OURS] == 1.0 and right[soccer_v0.BALL_X] == pytest.approx(20 / 105)
    assert right[soccer_v0.IS_GOALIE] == 0.0
    assert soccer_v0.observe(game.views(RIGHT)[0], 3, 4, 200, env.params)[soccer_v0.IS_GOALIE] == 1.0


def test_a_goal_gives_plus_one_to_the_scorers_and_minus_one_to_the_others():
    env = soccer_v0.parallel_env(rules=SHORT, deterministic=True)
    env.reset(seed=0)
    match = env.game.match
    match.change_mode(PlayMode.PLAY_ON)
    world = match.world
    world.position[1:] = [(-40.0 + 2.0 * seat, 30.0) for seat in range(match.num_players)]  # all out of the way
    world.velocity[:] = 0.0
    world.position[0] = (45.0, 0.0)
    world.position[1 + 9] = (44.3, 0.0)  # left_10, just behind the ball, facing the right goal
    world.body_angle[9] = 0.0
    kick = {"left_10": (int(ActionType.KICK), np.array([100.0, 0.0], np.float32))}
    for cycle in range(20):
        _, rewards, _, _, infos = env.step(kick if cycle == 0 else {})
        if infos["left_1"]["score"] != (0, 0):
            break
        assert set(rewards.values()) == {0.0}
    assert infos["left_1"]["play_mode"] == "goal_l"
    assert infos["left_4"]["score"] == (1, 0) and infos["right_4"]["score"] == (0, 1)
    assert all(rewards[f"left_{k}"] == 1.0 and rewards[f"right_{k}"] == -1.0 for k in range(1, 12))
    _, rewards, _, _, _ = env.step({})
    assert set(rewards.values()) == {0.0}


def test_before_a_kick_off_agents_are_placed_unless_they_move_themselves():
    env = soccer_v0.parallel_env(rules=SHORT)
    env.reset(seed=2)
    env.step({"left_2": Move(-20.0, -30.0)})
    match = env.game.match
    places = soccer_v0.KICK_OFF
    assert np.allclose(match.player(9), places[9])  # left_10 takes the kick-off
    assert np.allclose(match.player(1), (-20.0, -30.0))  # its own move
    assert np.allclose(match.player(11 + 9), (10.0, 0.0))  # the right side keeps out of the circle
    assert np.allclose(match.player(11 + 10), (10.0, -10.0))  # the right team's frame turned round
    manual = soccer_v0.parallel_env(rules=SHORT, auto_place=False)
    manual.reset(seed=2)
    before = manual.game.match.world.position.copy()
    manual.step({})
    assert np.array_equal(manual.game.match.world.position, before)


def test_an_opponent_team_by_name_plays_one_side():
    env = soccer_env("formation", parallel=True, rules=SHORT, max_cycles=80)
    assert env.possible_agents == [f"left_{k}" for k in range(1, 12)]
    env.reset(seed=0)
    cycles = 0
    while env.agents:
        _, _, terminations, truncations, infos = env.step({})
        cycles += 1
    assert cycles == 80 and all(truncations.values()) and not any(terminations.values())
    assert infos["left_1"]["play_mode"] == "kick_off_l"  # the agents did nothing: nobody kicked off
    assert np.allclose(env.game.match.player(11), (50.0, 0.0), atol=0.5)  # the formation team's goalie moved
    aec = soccer_env(FormationTeam(), right=3, opponent_side="left", rules=SHORT)
    assert aec.possible_agents == ["right_1", "right_2", "right_3"]
    with pytest.raises(ValueError, match="unknown team"):
        soccer_env("nobody")
    with pytest.raises(TypeError, match="teachers.envs.soccer_env"):
        soccer_v0.parallel_env(opponent="formation")


def test_agents_that_send_a_teams_commands_play_the_match_play_match_plays():
    rules = MatchRules(half_time=60, nr_extra_halfs=0, kick_off_wait=5)
    env = soccer_v0.parallel_env(rules=rules, opponent=FormationTeam(), auto_place=False)
    env.reset(seed=4)
    seed = env.match_seed
    team = FormationTeam()
    team.reset(LEFT, 11, seed)
    while env.agents:
        commands = team.act(env.game.views(LEFT))
        _, _, _, _, infos = env.step(dict(zip(env.agents, commands, strict=True)))
    record = play_match(FormationTeam(), FormationTeam(), rules=rules, seed=seed)
    assert env.game.match.calls == record.calls and infos["left_1"]["score"] == record.score


def _play(env, actions):
    out = []
    for action in actions:
        observations, rewards, _, _, infos = env.step(action)
        out.append((np.concatenate(list(observations.values())).tobytes(), infos["left_1"]["play_mode"]))
    return out + [env.state().tobytes()]


def _random_actions(env, count, seed):
    rng = np.random.default_rng(seed)
    low, high = [-100.0, -180.0], [100.0, 180.0]
    return [
        {agent: (int(rng.integers(6)), rng.uniform(low, high).astype(np.float32)) for agent in env.agents}
        for _ in range(count)
    ]


def test_copies_made_mid_match_play_on_as_the_original():
    env = soccer_v0.parallel_env(3, 3, rules=SHORT)
    env.reset(seed=5)
    actions = _random_actions(env, 60, 0)
    for action in actions[:20]:
        env.step(action)
    deep, pickled = copy.deepcopy(env), pickle.loads(pickle.dumps(env))
    expected = _play(env, actions[20:])
    assert _play(deep, actions[20:]) == expected
    assert _play(pickled, actions[20:]) == expected


def test_the_same_seed_and_actions_give_the_same_observations():
    def run(seed):
        env = soccer_v0.parallel_env(3, 3, rules=SHORT)
        observations, _ = env.reset(seed=seed)
        return [np.concatenate(list(observations.values())).tobytes()] + _play(env, _random_actions(env, 40, 1))

    assert run(3) == run(3)
    assert run(3) != run(4)


def test_actions_as_commands_and_unreadable_ones():
    env = soccer_v0.parallel_env(1, 1, rules=SHORT, action_set="low_box")
    env.reset(seed=0)
    _, _, _, _, infos = env.step({"left_1": [np.nan] * 8, "right_1": Kick(50.0, 0.0)})
    assert "finite" in infos["left_1"]["invalid_action"] and infos["right_1"]["invalid_action"] is None
    _, _, _, _, infos = env.step({"left_1": np.zeros(3), "right_1": Action(ActionType.TURN, 0.0, 30.0)})
    assert "8 numbers" in infos["left_1"]["invalid_action"]


def test_render_draws_the_whole_pitch():
    env = soccer_v0.parallel_env(2, 2, rules=SHORT, render_mode="rgb_array")
    env.reset(seed=0)
    image = env.render()
    assert image.ndim == 3 and image.shape[2] == 3 and image.shape[1] > image.shape[0]
    with pytest.raises(ValueError, match="render_mode"):
        soccer_v0.parallel_env(render_mode="human")


def test_supersuit_makes_a_vector_env_of_the_players():
    import supersuit

    env = soccer_v0.parallel_env(2, 2, rules=SHORT, action_set="low_box")
    vec = supersuit.pettingzoo_env_to_vec_env_v1(env)
    observations, _ = vec.reset(seed=0)
    assert observations.shape == (4, soccer_v0.observation_size(2, 2))
    observations, rewards, terminations, truncations, _ = vec.step(np.zeros((4, 8), np.float32))
    assert observations.shape == (4, 33) and rewards.shape == (4,)
