"""One pitch: rcssserver's, refused if overridden; the physics, the referee, the feature vectors, the
teachers' decoding and the renderer agree on where its lines, posts and landmarks are."""

import math

import pytest
from scenarios import place, scenario

from sim import features as F
from sim import render
from sim.actions import NOOP
from sim.geometry import FIXED_FIELDS, PITCH, Geometry
from sim.hfo import Outcome
from sim.params import ConfigError, ServerParams
from teachers.hfo import View


@pytest.mark.parametrize("key", FIXED_FIELDS)
def test_a_pitch_override_is_refused_naming_the_key(key, tmp_path):
    path = tmp_path / "server.toml"
    path.write_text(f"[server]\n{key} = 50.0\n")
    with pytest.raises(ConfigError, match=rf"{key} is fixed at {getattr(ServerParams(), key)}.*got 50\.0"):
        ServerParams.from_toml(path)
    with pytest.raises(ConfigError, match=key):
        ServerParams().replace(**{key: 50.0})
    assert ServerParams().replace(**{key: getattr(ServerParams(), key)}) == ServerParams()


def test_the_geometry_is_derived_from_the_server_params():
    assert Geometry.of(ServerParams()) == PITCH
    assert (PITCH.half_length, PITCH.half_width, PITCH.goal_half_width) == (52.5, 34.0, 7.01)
    assert (PITCH.penalty_box_x, PITCH.penalty_box_half_width) == (36.0, 20.16)
    assert PITCH.max_distance == F.MAX_DISTANCE == math.hypot(52.5, 68.0)
    assert (F.OUT_OF_BOUNDS_X, F.OUT_OF_BOUNDS_Y) == (57.75, 71.4)  # HFO's 1.1 x 52.5 and 1.05 x 68
    # HFO's placement: 0.1, 0.4 and 0.4 of the pitch's length and width
    assert (PITCH.offense_cell, PITCH.defense_x_min, PITCH.placement_half_width) == (10.5, 42.0, 27.2)
    assert F.LANDMARKS == PITCH.landmarks and len(F.LANDMARKS) == 11
    # a goal depth (drawn only) is no fixed field: the geometry follows it
    assert Geometry.of(ServerParams(goal_depth=3.0)).goal_depth == 3.0


def test_the_goal_post_landmarks_are_the_physical_posts_and_decode_there():
    game = scenario(offense=1, defense=1)
    landmarks = {name: (x, y) for name, x, y in F.LANDMARKS}
    attacked = {tuple(post) for post in game.world.posts if post[0] > 0}
    assert attacked == {landmarks["goal post top"], landmarks["goal post bottom"]}
    place(game, ball=(30.0, 5.0), players=[(20.0, 10.0), (PITCH.half_length, 0.0)], angles=[30.0, 180.0])
    o = game.observations()[0]
    view = View(o, game.specs[0])
    assert view.position == pytest.approx((20.0, 10.0), abs=1e-9)
    for index, name in ((F.GOAL_POST_TOP, "goal post top"), (F.GOAL_POST_BOTTOM, "goal post bottom")):
        assert view.where(index, index + 2) == pytest.approx(landmarks[name], abs=1e-9)
    # the goalie, in its own frame, sees its own goal (the offense's attacked one) at x = -half_length
    goalie = View(game.observations()[1], game.specs[1])
    assert goalie.position == pytest.approx((-PITCH.half_length, 0.0), abs=1e-9)
    # the edge proximities measure the distance to the pitch's lines
    place(game, ball=(30.0, 5.0), players=[(PITCH.half_length, PITCH.half_width), (40.0, 0.0)])
    o = game.observations()[0]
    assert o[F.OUT_OF_BOUNDS_START + 1] == 1.0 and o[F.OUT_OF_BOUNDS_START + 3] == 1.0


@pytest.mark.parametrize(
    "ball_y, outcome",
    [(PITCH.goal_half_width - 0.3, Outcome.GOAL), (PITCH.goal_half_width + 0.3, Outcome.OUT_OF_BOUNDS)],
)
def test_the_referee_scores_between_the_landmark_posts(ball_y, outcome):
    game = scenario()
    place(game, ball=(PITCH.half_length - 2.0, ball_y), players=[(20.0, -20.0)], ball_velocity=(2.0, 0.0))
    for _ in range(20):
        status = game.step([NOOP]).status
        if status != Outcome.IN_GAME:
            break
    assert status == outcome


def test_the_renderer_draws_the_lines_where_the_geometry_puts_them():
    game = scenario(offense=1, defense=1)
    place(game, ball=(5.0, -5.0), players=[(3.0, -3.0), (4.0, -4.0)])
    scale = 8.0
    image = render.render_pitch(game.world, 1, scale=scale)
    x_min, y_min = -2.0, -(PITCH.half_width + 2.0)

    def colour(x, y):
        return tuple(image[int((y - y_min) * scale), int((x - x_min) * scale)])

    g = PITCH
    assert colour(g.half_length, 25.0) == render.LINE  # goal line
    assert colour(20.0, g.half_width) == render.LINE  # touch line
    assert colour(g.penalty_box_x, 10.0) == render.LINE  # penalty box front
    assert colour(45.0, -g.penalty_box_half_width) == render.LINE  # penalty box side
    assert colour(0.0, 20.0) == render.LINE  # halfway line
    assert colour(g.centre_circle_radius, 0.0) == render.LINE
    assert colour(g.half_length + 1.0, g.goal_half_width - 0.5) != render.GRASS  # inside the goal
    assert colour(g.half_length + 1.0, g.goal_half_width + 0.5) == render.GRASS  # beside it
    assert colour(45.0, 25.0) == render.GRASS
    assert image.shape[:2] == (int(2 * (g.half_width + 2.0) * scale), int((g.half_length + 5.0) * scale))
