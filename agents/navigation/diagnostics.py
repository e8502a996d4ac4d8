"""Why a CNN can or cannot fit a room teacher: how far the teacher's action is a function of the frame.

``flag_column_bound`` plays the flag teacher and records, for every frame, the image column of the
flag in the CNN's input (or "not in view") and the teacher's action. The best any classifier can do
from that column alone is to answer the most frequent action of each column; its accuracy is
``bound``. The frame shows more than the column (the flag's size, the room), but the teacher's
action depends on nothing else in view: it is a function of the bearing, and, out of view, of where
the flag is (oracle) or of nothing (memoryless). Frames in columns with mixed actions are aliased:
the picture lacks what the teacher used (a bearing finer than a pixel, or a flag out of view).
"""

from __future__ import annotations

import math

import numpy as np

from sim.arenas.tasks import RoomArena
from teachers.navigation import RoomTeacher, bearing, in_view

OUT_OF_VIEW = -1


def flag_column(arena: RoomArena, width: int) -> int:
    """Column of the flag's centre in a frame ``width`` pixels wide, or ``OUT_OF_VIEW``."""
    if not in_view(arena, arena.flag):
        return OUT_OF_VIEW
    half = math.radians(arena.camera.horizontal_fov_deg) / 2
    focal = (width / 2) / math.tan(half)
    column = int(math.floor(width / 2 - math.tan(bearing(arena, arena.flag)) * focal))
    return min(max(column, 0), width - 1)


def flag_column_bound(*, memoryless: bool, aim_tolerance_deg: float, downsample: int, rounds: int, seed: int) -> dict:
    """Best accuracy from the flag's column, the share of frames out of view, and the share of
    frames in columns where the teacher's actions are mixed (none more than 90% of the column)."""
    arena = RoomArena("flag")
    teacher = RoomTeacher(arena, memoryless=memoryless, aim_tolerance_deg=aim_tolerance_deg)
    width = arena.camera.width // downsample
    columns, actions = [], []
    for r in range(rounds):
        arena.reset(np.random.default_rng([seed, r]))
        while not arena.done:
            action = teacher.act(None)
            columns.append(flag_column(arena, width))
            actions.append(action)
            arena.step(action)
    columns, actions = np.array(columns), np.array(actions)
    best = mixed = 0
    for column in np.unique(columns):
        counts = np.bincount(actions[columns == column])
        best += int(counts.max())
        if counts.max() < 0.9 * counts.sum():
            mixed += int(counts.sum())
    return {
        "frames": len(actions),
        "bound": best / len(actions),
        "out_of_view": float((columns == OUT_OF_VIEW).mean()),
        "mixed": mixed / len(actions),
        "actions": np.bincount(actions, minlength=3).tolist(),
    }


def nearest_visible_floor(arena: RoomArena) -> float:
    """Forward distance (m) of the nearest floor the camera sees: the centre of its lowest row."""
    cam = arena.camera
    focal_y = (cam.height / 2) / math.tan(math.radians(cam.vertical_fov_deg) / 2)
    return cam.eye_height * focal_y / (cam.height / 2 - 0.5)


def line_in_picture(arena: RoomArena, spacing: float = 0.02) -> bool:
    """Whether any point of the line lies on the floor the camera sees (a convex room hides no floor)."""
    points = []
    for a, b in zip(arena.line[:-1], arena.line[1:], strict=True):
        n = max(2, int(np.linalg.norm(b - a) / spacing))
        points.append(a + np.linspace(0.0, 1.0, n)[:, None] * (b - a))
    rel = np.concatenate(points) - arena.position
    c, s = math.cos(arena.heading), math.sin(arena.heading)
    forward, lateral = rel[:, 0] * c + rel[:, 1] * s, -rel[:, 0] * s + rel[:, 1] * c
    half = math.tan(math.radians(arena.camera.horizontal_fov_deg) / 2)
    return bool(((forward >= nearest_visible_floor(arena)) & (np.abs(lateral) <= forward * half)).any())


def line_blind_frames(*, rounds: int, seed: int, aim_tolerance_deg: float) -> dict:
    """The line teacher's frames that show no line at all, and its actions in them: the picture cannot
    say whether, or which way, it turns there."""
    arena = RoomArena("line")
    teacher = RoomTeacher(arena, aim_tolerance_deg=aim_tolerance_deg)
    blind, actions = [], []
    for r in range(rounds):
        arena.reset(np.random.default_rng([seed, r]))
        while not arena.done:
            action = teacher.act(None)
            blind.append(not line_in_picture(arena))
            actions.append(action)
            arena.step(action)
    blind, actions = np.array(blind), np.array(actions)
    return {
        "frames": len(actions),
        "blind": float(blind.mean()),
        "blind_actions": np.bincount(actions[blind], minlength=3).tolist(),
        "nearest_floor": nearest_visible_floor(arena),
    }
