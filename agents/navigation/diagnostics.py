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

from agents.navigation.cnn import downsample_frames
from sim.arenas.tasks import DISK_RADIUS, RoomArena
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


def _render(arena: RoomArena, *, floor: np.ndarray | None = None, sprites=None) -> np.ndarray:
    """The agent's frame with another floor texture and/or sprite list (the arena is left as it was)."""
    room = arena.room
    kept = room.floor
    if floor is not None:
        room.floor = floor
    try:
        return arena.renderer.render(room, arena.position, arena.heading, arena.sprites if sprites is None else sprites)
    finally:
        room.floor = kept


def _bare_floor(arena: RoomArena) -> np.ndarray:
    """The room's floor texture with the tiles only (no line, no disks)."""
    kept = arena.room.floor
    arena.room.paint_floor()
    bare, arena.room.floor = arena.room.floor, kept
    return bare


def _without_disk(arena: RoomArena, disk) -> np.ndarray:
    kept = arena.room.floor
    arena.room.floor = kept.copy()
    arena.room.paint_disk(disk, DISK_RADIUS, None)
    floor, arena.room.floor = arena.room.floor, kept
    return floor


def item_visibility(
    task: str, *, memoryless: bool, aim_tolerance_deg: float, downsample: int, rounds: int, seed: int
) -> dict:
    """Whether what the teacher acts on is drawn in the frame the CNN gets, measured by rendering.

    For every frame of ``rounds`` teacher rounds the frame is rendered again without the task's
    items (the flag, the trophy and the decoy, the line, the disks); when the two are equal after
    ``downsample``, the frame shows none of them. A policy deciding from the frame must answer one
    action in all such frames (they differ only in the room, which the teacher ignores), so
    ``bound``, the share of frames a classifier can match when it answers the teacher's most
    frequent action there and every other frame right, is the best accuracy of any frame -> action
    map. ``aim_hidden``: the frames in which the teacher steers at an item that is not drawn
    (the flag; the trophy; the disk it chose), with its actions there.
    """
    arena = RoomArena(task)
    teacher = RoomTeacher(arena, memoryless=memoryless, aim_tolerance_deg=aim_tolerance_deg)
    blank, aim_hidden, actions = [], [], []
    for r in range(rounds):
        arena.reset(np.random.default_rng([seed, r]))
        bare = _bare_floor(arena)
        while not arena.done:
            action = teacher.act(None)
            aim = teacher.aim(arena)
            frame = downsample_frames(arena.observation()[None], downsample)
            empty = downsample_frames(_render(arena, floor=bare, sprites=[])[None], downsample)
            shows = bool((frame != empty).any())
            hidden = False
            if aim is not None and shows:
                if task == "disks":
                    without = _render(arena, floor=_without_disk(arena, aim))
                elif task in ("flag", "object"):
                    target = arena.flag if task == "flag" else arena.trophy
                    keep = [s for s in arena.sprites if (s.x, s.y) != (target[0], target[1])]
                    without = _render(arena, sprites=keep)
                else:
                    without = None
                hidden = without is not None and not (frame != downsample_frames(without[None], downsample)).any()
            elif aim is not None and task != "line":
                hidden = True
            blank.append(not shows)
            aim_hidden.append(hidden)
            actions.append(action)
            arena.step(action)
    blank, aim_hidden, actions = np.array(blank), np.array(aim_hidden), np.array(actions)
    blank_actions = np.bincount(actions[blank], minlength=3)
    return {
        "frames": len(actions),
        "blank": float(blank.mean()),
        "blank_actions": blank_actions.tolist(),
        "bound": 1.0 - (int(blank.sum()) - int(blank_actions.max())) / len(actions),
        "aim_hidden": float(aim_hidden.mean()),
        "aim_hidden_actions": np.bincount(actions[aim_hidden], minlength=3).tolist(),
        "actions": np.bincount(actions, minlength=3).tolist(),
    }
