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
