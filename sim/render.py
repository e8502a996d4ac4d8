"""Drawing the pitch to an RGB array with numpy only (no window, no display).

The colours here are the only definition of the pitch's and the teams' colours: ``render_pitch``
and the Rerun replays and live views (``league.replay``) both draw with them."""

from __future__ import annotations

import numpy as np

from sim.geometry import Geometry

GRASS = (34, 120, 50)
LINE = (235, 235, 235)
GOAL = (200, 200, 200)
OFFENSE = (220, 50, 40)
DEFENSE = (40, 90, 220)
GOALIE = (250, 200, 30)
BALL = (255, 255, 255)
HEADING = (0, 0, 0)
#: a full match's goalies (``sim.match``): the left team's in yellow, the right team's in cyan; the
#: field players wear their side's colour, the left team red (``OFFENSE``) and the right blue (``DEFENSE``)
LEFT_GOALIE = GOALIE
RIGHT_GOALIE = (40, 210, 210)


def player_colour(team: str, goalie: bool) -> tuple[int, int, int]:
    """A player's colour: the goalie's, or its team's (``"offense"`` or ``"defense"``)."""
    return GOALIE if goalie else OFFENSE if team == "offense" else DEFENSE


def side_colour(side: int, goalie: bool) -> tuple[int, int, int]:
    """A full-match player's colour: ``side`` 1 is the left team (red, its goalie yellow), -1 the right
    team (blue, its goalie cyan)."""
    if side == 1:
        return LEFT_GOALIE if goalie else OFFENSE
    return RIGHT_GOALIE if goalie else DEFENSE


def render_pitch(world, offense: int, half: bool = True, scale: float = 8.0) -> np.ndarray:
    """An (H, W, 3) uint8 image of the world: the attacked half by default (HFO's view), or the
    whole pitch. ``scale`` is pixels per metre."""
    g = Geometry.of(world.params)
    goal_x, touch_y, box_x, box_y = g.half_length, g.half_width, g.penalty_box_x, g.penalty_box_half_width
    x_max = goal_x + 3.0
    x_min = -2.0 if half else -x_max
    y_min, y_max = -(touch_y + 2.0), touch_y + 2.0
    width, height = int((x_max - x_min) * scale), int((y_max - y_min) * scale)
    image = np.empty((height, width, 3), dtype=np.uint8)
    image[:] = GRASS
    ys, xs = np.mgrid[0:height, 0:width]
    px = x_min + (xs + 0.5) / scale
    py = y_min + (ys + 0.5) / scale
    thickness = 0.6 / scale * 1.5
    lines = np.zeros((height, width), dtype=bool)
    inside_x = (px >= -goal_x) & (px <= goal_x)
    inside_y = (py >= -touch_y) & (py <= touch_y)
    for x in (-goal_x, 0.0, goal_x):  # goal lines and the halfway line
        lines |= (np.abs(px - x) < thickness) & inside_y
    for x in (box_x, -box_x):  # the penalty boxes' front lines
        lines |= (np.abs(px - x) < thickness) & (np.abs(py) <= box_y)
    for y in (-touch_y, touch_y):
        lines |= (np.abs(py - y) < thickness) & inside_x
    for y in (-box_y, box_y):
        lines |= (np.abs(py - y) < thickness) & (np.abs(px) >= box_x) & inside_x
    lines |= np.abs(np.hypot(px, py) - g.centre_circle_radius) < thickness
    image[lines] = LINE
    goal = (np.abs(py) <= g.goal_half_width) & (np.abs(px) > goal_x) & (np.abs(px) < goal_x + g.goal_depth)
    image[goal] = GOAL

    def disc(x, y, radius, colour):
        mask = (px - x) ** 2 + (py - y) ** 2 <= radius**2
        image[mask] = colour

    for index, (x, y) in enumerate(world.position[1:]):
        colour = player_colour("offense" if index < offense else "defense", bool(world.goalies[index]))
        disc(x, y, max(world.params.player_size * 2.0, 1.2), colour)
        heading = np.radians(world.body_angle[index])
        disc(x + 1.2 * np.cos(heading), y + 1.2 * np.sin(heading), 0.45, HEADING)
    ball = world.position[0]
    disc(ball[0], ball[1], 0.8, BALL)
    return image
