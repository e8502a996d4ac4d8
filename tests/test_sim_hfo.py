"""HFO's referee, placement and trial loop: scenario tests with exact states, noise off. The rules
are HFORef's (rcssserver ``src/referee.cpp``); tests/test_fidelity_referee.py holds them to the
server's recorded trials."""

import numpy as np
import pytest
from scenarios import place, scenario

import teachers
from sim.actions import NOOP, Dash, Turn
from sim.geometry import PITCH
from sim.hfo import TURNOVER_TIME, HFOConfig, HFOGame, Outcome, Referee, judge_states, run_trials, trial_seed
from sim.params import ConfigError, ServerParams
from sim.perception import NEVER_SEEN

FAR = (20.0, -20.0)  #: a player far from everything
REACH = ServerParams().player_size + ServerParams().ball_size + ServerParams().kickable_margin  #: 1.085 m


def referee(offense=1, defense=1, **limits) -> Referee:
    return Referee(HFOConfig(offense=offense, defense=defense, **limits), ServerParams())


def judge_path(ref: Referee, balls, players) -> list[Outcome]:
    """The referee's calls over a path: ``balls[0]`` the placement, one call per later state."""
    ref.start(balls[0])
    return [ref.judge(cycle, balls[cycle], players[cycle]) for cycle in range(1, len(balls))]


def run_until_end(game, actions, limit=200):
    for _ in range(limit):
        result = game.step(actions)
        if result.status != Outcome.IN_GAME:
            return result.status
    return Outcome.IN_GAME


def test_ball_inside_the_posts_is_a_goal():
    game = scenario()
    place(game, ball=(50.0, 3.0), players=[(20.0, -20.0)], ball_velocity=(2.0, 0.0))
    assert run_until_end(game, [NOOP]) == Outcome.GOAL


def test_ball_just_outside_the_posts_is_out_of_bounds():
    game = scenario()
    place(game, ball=(50.0, 7.3), players=[(20.0, -20.0)], ball_velocity=(2.0, 0.0))
    assert run_until_end(game, [NOOP]) == Outcome.OUT_OF_BOUNDS


@pytest.mark.parametrize("ball, velocity", [((30.0, 33.0), (0.0, 1.5)), ((2.0, 0.0), (-1.5, 0.0))])
def test_ball_leaving_the_half_is_out_of_bounds(ball, velocity):
    game = scenario()
    place(game, ball=ball, players=[(20.0, -20.0)], ball_velocity=velocity)
    assert run_until_end(game, [NOOP]) == Outcome.OUT_OF_BOUNDS


def test_out_of_bounds_is_called_the_cycle_after_the_ball_left():
    """HFO judges the previous cycle's ball (``HFORef::inHFOArea(M_prev_ball_pos)``)."""
    balls = [(1.0, 0.0), (0.5, 0.0), (-0.2, 0.0), (-0.9, 0.0)]
    calls = judge_path(referee(), np.array(balls), np.array([[FAR, (52.5, 0.0)]] * 4))
    assert calls == [Outcome.IN_GAME, Outcome.IN_GAME, Outcome.OUT_OF_BOUNDS]
    # the lines belong to the half: a ball on the touch line is in
    on_line = judge_path(referee(), np.array([(30.0, 33.0), (30.0, 34.0), (30.0, 34.0)]), np.array([[FAR, FAR]] * 3))
    assert on_line == [Outcome.IN_GAME, Outcome.IN_GAME]


def test_a_goal_is_where_the_balls_path_crosses_the_goal_line():
    """``Referee::crossGoalLine``: the line ``ball_size`` behind x = 52.5, the crossing point
    interpolated on the cycle's path, inside the posts' outer edges (7.01 + 0.06)."""
    line, mouth = PITCH.half_length + ServerParams().ball_size, PITCH.goal_half_width + ServerParams().goal_post_radius
    players = np.array([[FAR, (60.0, 30.0)]] * 2)

    def call(start, end):
        return judge_path(referee(), np.array([start, end]), players)[0]

    # ends outside the post but crossed inside it: a goal
    assert call((52.0, mouth - 0.5), (53.5, mouth + 0.5)) == Outcome.GOAL
    # ends inside but crossed outside: no goal (out of bounds the next cycle)
    assert call((52.4, mouth + 0.4), (53.0, mouth - 0.2)) == Outcome.IN_GAME
    # over x = 52.5 but not over the line: no goal yet, and out the next cycle unless it goes in then
    assert call((52.0, 0.0), (line - 0.01, 0.0)) == Outcome.IN_GAME
    ref = referee()
    assert judge_path(ref, np.array([(52.0, 0.0), (52.55, 0.0), (52.7, 0.0)]), np.array([[FAR, FAR]] * 3)) == [
        Outcome.IN_GAME,
        Outcome.GOAL,
    ]
    assert judge_path(ref, np.array([(52.0, 0.0), (52.55, 0.0), (52.56, 0.0)]), np.array([[FAR, FAR]] * 3)) == [
        Outcome.IN_GAME,
        Outcome.OUT_OF_BOUNDS,
    ]


def test_a_goalie_reaching_the_ball_captures_it():
    game = scenario(defense=1)
    place(game, ball=(48.0, 0.0), players=[(30.0, 20.0), (51.0, 0.0)], angles=[0.0, 180.0])
    assert run_until_end(game, [NOOP, Dash(100, 0)]) == Outcome.CAPTURED_BY_DEFENSE


def test_a_field_defender_captures_after_two_cycles_of_possession_called_the_next():
    """``M_take_time >= TURNOVER_TIME`` is checked before the cycle's possession is counted."""
    game = scenario(defense=2)
    place(game, ball=(40.0, 10.0), players=[(20.0, -20.0), (52.0, 0.0), (40.0, 10.9)])
    calls = [game.step([NOOP, NOOP, NOOP]).status for _ in range(TURNOVER_TIME + 1)]
    assert calls == [Outcome.IN_GAME] * TURNOVER_TIME + [Outcome.CAPTURED_BY_DEFENSE]
    assert game.cycle == TURNOVER_TIME + 1


def test_the_take_time_adds_up_over_cycles_apart():
    """Only offense possession resets the take time: a defender's touches cycles apart add up."""
    near, away = (30.0, 0.9), (30.0, 5.0)
    # the placement, then a touch at cycle 1, three cycles away, a touch at cycle 5, away at cycle 6
    path = [away, near, away, away, away, near, away]
    balls = np.array([(30.0, 0.0)] * len(path))
    players = np.array([[FAR, (52.5, 0.0), spot] for spot in path])
    assert judge_path(referee(defense=2), balls, players) == [Outcome.IN_GAME] * 5 + [Outcome.CAPTURED_BY_DEFENSE]
    # an offense touch in between (cycle 3) wipes the first one out
    players[3, 0] = (29.5, 0.0)
    assert Outcome.CAPTURED_BY_DEFENSE not in judge_path(referee(defense=2), balls, players)


def test_a_contested_ball_is_the_offenses_but_the_goalie_always_captures():
    """The scan stops at the first defender within reach and an offense player before it resets
    the take time; the goalie as the holder ends the trial whoever else is near."""
    ball = (40.0, 0.0)
    contested = np.array([[(40.0, -0.9), (52.5, 0.0), (40.0, 0.9)]] * 10)
    assert set(judge_path(referee(defense=2), np.array([ball] * 10), contested)) == {Outcome.IN_GAME}
    goalie = np.array([[(40.0, -0.9), (40.0, 0.9)]] * 3)
    assert judge_path(referee(), np.array([ball] * 3), goalie)[0] == Outcome.CAPTURED_BY_DEFENSE
    # the reach is strict: a centre exactly the kickable area away is not within
    edge = np.array([[FAR, (40.0 + REACH, 0.0)]] * 3)
    assert set(judge_path(referee(), np.array([ball] * 3), edge)) == {Outcome.IN_GAME}


def test_untouched_ball_ends_out_of_time_when_above_100_cycles():
    """``M_untouched_time > untouched_time``, counted from the first judged cycle: the server's
    102-cycle trial of tests/golden/outcome_time_1."""
    game = scenario()
    place(game, ball=(30.0, 0.0), players=[(10.0, 0.0)])
    assert run_until_end(game, [NOOP], limit=300) == Outcome.OUT_OF_TIME
    assert game.cycle == game.config.untouched_time + 2
    calls = judge_path(referee(untouched_time=5), np.array([(30.0, 0.0)] * 10), np.array([[FAR, (52.5, 0.0)]] * 10))
    assert calls.index(Outcome.OUT_OF_TIME) + 1 == 7


def test_frames_per_trial_limits_a_trial_strictly():
    """``time - start > frames_per_trial``: a trial lasts frames_per_trial + 1 cycles."""
    game = scenario(frames_per_trial=30)
    place(game, ball=(30.0, 0.0), players=[(29.0, 0.0)])  # kickable all along: never untouched
    assert run_until_end(game, [NOOP]) == Outcome.OUT_OF_TIME
    assert game.cycle == 31
    record = game.record(0, 0)
    assert record.cycles == 31


def test_judge_states_reports_a_trial_still_in_game():
    balls, players = np.array([(30.0, 0.0)] * 4), np.array([[(29.5, 0.0), (52.5, 0.0)]] * 4)
    assert judge_states(HFOConfig(), balls, players) == (Outcome.IN_GAME, 3)


def test_exactly_the_trials_asked_for():
    config = HFOConfig(trials=7, seed=3)
    records = run_trials(config, [teachers.make("teacher"), teachers.make("goalie")])
    assert [r.trial for r in records] == list(range(7))
    assert all(r.outcome != Outcome.IN_GAME for r in records)


def test_same_seed_gives_bit_identical_trajectories_with_noise_on():
    config = HFOConfig(trials=3, seed=11)
    first = run_trials(config, [teachers.make("teacher"), teachers.make("goalie")], record_trajectories=True)
    second = run_trials(config, [teachers.make("teacher"), teachers.make("goalie")], record_trajectories=True)
    for a, b in zip(first, second, strict=True):
        assert a.outcome == b.outcome and a.cycles == b.cycles
        for key in a.trajectory:
            assert np.array_equal(a.trajectory[key], b.trajectory[key]), key
    other = run_trials(
        config.replace(seed=12), [teachers.make("teacher"), teachers.make("goalie")], record_trajectories=True
    )
    assert not np.array_equal(first[0].trajectory["ball"][:5], other[0].trajectory["ball"][:5])


@pytest.mark.parametrize("offense, defense", [(1, 1), (2, 2)])
def test_a_trial_replays_alone_from_its_seed(offense, defense):
    config = HFOConfig(offense=offense, defense=defense, trials=12, seed=8)

    def policies():
        return (
            [teachers.make("offense") for _ in range(offense)]
            + [teachers.make("goalie")]
            + [teachers.make("defender") for _ in range(defense - 1)]
        )

    whole = run_trials(config, policies(), record_trajectories=True)
    for trial in range(config.trials):
        alone = run_trials(config, policies(), first_trial=trial, trials=1, record_trajectories=True)[0]
        assert alone.seed == whole[trial].seed == trial_seed(8, trial)
        for key, values in alone.trajectory.items():
            assert np.array_equal(values, whole[trial].trajectory[key]), (trial, key)


def test_placement_puts_the_offense_on_distinct_cells_around_the_ball():
    """``HFORef::resetField``: every offense player in its own 10.5 m cell (offsets -2..2) from the
    ball, clipped to x in [-0.1, 52.5], |y| <= 27.2; the goalie at the goal's centre, the other
    defenders in front of the goal; nobody moving."""
    game = HFOGame(HFOConfig(offense=4, defense=3))
    cells = set(PITCH.offense_cells)
    for seed in range(60):
        game.reset(seed)
        ball = game.world.position[0]
        assert 0.0 <= ball[0] <= 0.2 * 52.5 and abs(ball[1]) <= 0.8 * 34
        offense = game.world.position[1:5]
        assert np.all(offense[:, 0] >= -0.1) and np.all(offense[:, 0] <= 52.5) and np.all(np.abs(offense[:, 1]) <= 27.2)
        inside = (offense[:, 0] > -0.1) & (offense[:, 0] < 52.5) & (np.abs(offense[:, 1]) < 27.2)
        found = [tuple(np.floor((spot - ball) / 10.5).astype(int)) for spot in offense[inside]]
        assert set(found) <= cells and len(set(found)) == len(found)
        assert np.allclose(game.world.position[5], (52.5, 0.0))  # the goalie
        assert np.all(game.world.position[6:, 0] >= 42.0) and np.all(np.abs(game.world.position[6:, 1]) <= 27.2)
        assert np.all(game.world.velocity == 0.0)


@pytest.mark.parametrize("on_ball", [1, 3, -1])
def test_the_offense_player_on_the_ball_starts_just_behind_it(on_ball):
    game = HFOGame(HFOConfig(offense=3, defense=1, offense_on_ball=on_ball))
    chosen = set()
    for seed in range(40):
        game.reset(seed)
        ball = game.world.position[0]
        behind = [k for k in range(3) if np.array_equal(game.world.position[1 + k], (ball[0] - 0.1, ball[1]))]
        assert len(behind) == 1
        chosen.add(behind[0] + 1)
    assert chosen == ({1, 2, 3} if on_ball == -1 else {on_ball})


def test_players_start_facing_the_other_goal_or_at_uniform_angles():
    """HFO keeps the previous trial's angles, which for players that attack and defend are close to
    facing the other team's goal: Touchline starts there (its trials draw from their own seeds
    alone), or draws them uniformly on request (docs/FIDELITY.md, Placement)."""
    game = HFOGame(HFOConfig(offense=2, defense=2))
    for seed in range(5):
        game.reset(seed)
        assert game.world.body_angle.tolist() == [0.0, 0.0, 180.0, 180.0]
    game = HFOGame(HFOConfig(offense=2, defense=2, body_angles="uniform"))
    angles = []
    for seed in range(200):
        game.reset(seed)
        angles.append(game.world.body_angle.copy())
    angles = np.array(angles)
    game.reset(7)
    assert np.array_equal(game.world.body_angle, angles[7])
    assert np.all(np.abs(angles) <= 180.0)
    assert np.histogram(angles, bins=8, range=(-180, 180))[0].min() > 60
    with pytest.raises(ConfigError, match="body_angles"):
        HFOConfig(body_angles="random")


def test_a_run_carries_angles_and_beliefs_into_the_next_trial_as_hfo_does():
    """``carry="run"``: from the second trial on every player keeps its body and neck angles and each
    seat its beliefs (``Player::place`` moves a player and leaves its angles; the agent process
    keeps its world model); ``carry="trial"`` starts every trial afresh, from its seed alone."""

    def end_of_first_trial(carry):
        game = HFOGame(HFOConfig(carry=carry, start_noops=0))
        game.reset(1)
        for _ in range(15):
            game.step([Turn(30.0), Turn(-20.0)])
        return game, game.world.body_angle.copy(), game.perception.neck.copy()

    game, angles, necks = end_of_first_trial("run")
    assert not np.allclose(angles, [0.0, 180.0]) and not np.allclose(necks, 0.0)
    cycles = game.perception.cycles
    game.reset(2)
    assert np.array_equal(game.world.body_angle, angles)
    assert game.perception.cycles == cycles + 1  # the visual sender's phase goes on
    # neither seat sees the new ball in the new trial's first look (seed 2): both still believe the
    # old one, seen one and two cycles before
    assert not game.perception.visible[:, 0].any()
    assert game.perception.memory_age[:, 0].tolist() == [1, 2]
    assert not np.allclose(game.perception.neck, [0.0, 0.0])  # the necks turned by their rule, not set ahead
    game, angles, _ = end_of_first_trial("trial")
    game.reset(2)
    assert game.world.body_angle.tolist() == [0.0, 180.0]
    assert game.perception.cycles == 1
    assert np.array_equal(game.perception.neck, [0.0, 0.0])  # a fresh trial's first look: ahead
    assert game.perception.memory_age[0, 0] >= NEVER_SEEN  # seat 0 does not see it: it knows of no ball
    with pytest.raises(ConfigError, match="carry"):
        HFOConfig(carry="always")


def test_the_first_cycles_of_a_trial_are_noops_as_hfos_api_plays_them():
    game = HFOGame(HFOConfig(deterministic=True, start_noops=2))
    game.reset(3)
    start = game.world.position.copy()
    for _ in range(2):
        game.step([Dash(100.0, 0.0), NOOP])
        assert game.last_actions[0][0] == Dash(100.0, 0.0).type  # what the policy chose is kept
        assert game.last_commands[0][0] == game.last_commands[1][0]  # but NOOP was executed
    assert np.allclose(game.world.position, start)
    game.step([Dash(100.0, 0.0), NOOP])
    assert not np.allclose(game.world.position[1], start[1])
    assert game.invalid_actions == [0, 0]
    with pytest.raises(ConfigError, match="start_noops"):
        HFOConfig(start_noops=-1)


def test_bad_actions_never_raise_and_are_counted():
    game = HFOGame(HFOConfig())
    game.reset(1)
    bad = [(float("nan"), 1, 2), "kick", (99, 0, 0), (0, float("inf"), 0), None, (3, "x", 0), object()]
    for action in bad:
        result = game.step([action, NOOP])
        if result.status != Outcome.IN_GAME:
            game.reset(1)
    assert sum(game.invalid_actions) >= 1
    game.reset(2)
    game.step([(0, 1e9, -1e9), NOOP])
    assert "clipped" in game.last_invalid[0]


def test_a_policy_that_raises_plays_noop():
    class Broken(teachers.ThesisTeacher):
        def act(self, observation):
            raise RuntimeError("boom")

    records = run_trials(HFOConfig(trials=2), [Broken(), teachers.make("goalie")])
    assert all(r.invalid_actions == r.cycles for r in records)
    game = HFOGame(HFOConfig())
    game.reset(0)
    game.step([RuntimeError("boom"), NOOP])
    assert game.last_invalid[0] == "the policy raised RuntimeError: boom"


@pytest.mark.parametrize(
    "change",
    [{"offense": 0}, {"defense": 12}, {"ball_x_min": 0.5, "ball_x_max": 0.1}, {"features": "pixels"}, {"trials": -1}],
)
def test_bad_configs_are_refused_with_a_reason(change):
    with pytest.raises(ConfigError):
        HFOConfig().replace(**change)


def test_config_from_toml_names_unknown_keys(tmp_path):
    path = tmp_path / "hfo.toml"
    path.write_text("[hfo]\noffense = 2\nbogus = 1\n")
    with pytest.raises(ConfigError, match="bogus"):
        HFOConfig.from_toml(path)
    path.write_text("[hfo]\noffense = 'two'\n")
    with pytest.raises(ConfigError, match="offense"):
        HFOConfig.from_toml(path)
    path.write_text("[hfo\n")
    with pytest.raises(ConfigError, match="TOML"):
        HFOConfig.from_toml(path)
