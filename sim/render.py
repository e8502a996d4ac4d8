"""Drawing the pitch to an RGB array with numpy only (no window, no display)."""

from __future__ import annotations

import numpy as np

GRASS = (34, 120, 50)
LINE = (235, 235, 235)
OFFENSE = (220, 50, 40)
DEFENSE = (40, 90, 220)
GOALIE = (250, 200, 30)
BALL = (255, 255, 255)


def render_pitch(world, offense: int, half: bool = True, scale: float = 8.0) -> np.ndarray:
    """An (H, W, 3) uint8 image of the world: the attacked half by default (HFO's view), or the
    whole pitch. ``scale`` is pixels per metre."""
    x_min, x_max = (-2.0, 55.5) if half else (-55.5, 55.5)
    y_min, y_max = -36.0, 36.0
    width, height = int((x_max - x_min) * scale), int((y_max - y_min) * scale)
    image = np.empty((height, width, 3), dtype=np.uint8)
    image[:] = GRASS
    ys, xs = np.mgrid[0:height, 0:width]
    px = x_min + (xs + 0.5) / scale
    py = y_min + (ys + 0.5) / scale
    thickness = 0.6 / scale * 1.5
    lines = np.zeros((height, width), dtype=bool)
    inside_x = (px >= -52.5) & (px <= 52.5)
    inside_y = (py >= -34) & (py <= 34)
    for x in (-52.5, 0.0, 52.5, 36.0, -36.0):
        span = inside_y if abs(x) != 36.0 else (np.abs(py) <= 20.16)
        lines |= (np.abs(px - x) < thickness) & span
    for y in (-34.0, 34.0):
        lines |= (np.abs(py - y) < thickness) & inside_x
    for y in (-20.16, 20.16):
        lines |= (np.abs(py - y) < thickness) & (np.abs(px) >= 36.0) & inside_x
    lines |= np.abs(np.hypot(px, py) - 9.15) < thickness
    image[lines] = LINE
    goal = (np.abs(py) <= 7.01) & (np.abs(px) > 52.5) & (np.abs(px) < 55.0)
    image[goal] = (200, 200, 200)

    def disc(x, y, radius, colour):
        mask = (px - x) ** 2 + (py - y) ** 2 <= radius**2
        image[mask] = colour

    for index, (x, y) in enumerate(world.position[1:]):
        if index < offense:
            colour = OFFENSE
        else:
            colour = GOALIE if world.goalies[index] else DEFENSE
        disc(x, y, max(world.params.player_size * 2.0, 1.2), colour)
        heading = np.radians(world.body_angle[index])
        disc(x + 1.2 * np.cos(heading), y + 1.2 * np.sin(heading), 0.45, (0, 0, 0))
    ball = world.position[0]
    disc(ball[0], ball[1], 0.8, BALL)
    return image
