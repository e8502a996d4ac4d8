"""First-person rooms: rendering, collisions, task endings, and the oracle teachers."""

import math

import numpy as np
import pytest

from sim.arenas.rooms import Camera, RayCaster, Room
from sim.arenas.tasks import (
    LINE_FAIL_DISTANCE,
    REWARD_COLLISION,
    REWARD_TARGET,
    Outcome,
    RoomAction,
    RoomArena,
)
from sim.arenas.tasks import TASKS as ROOM_TASKS
from teachers.navigation import RoomTeacher


def frames(task, seed, actions=(0, 1, 0, 2, 0)):
    arena = RoomArena(task)
    arena.reset(np.random.default_rng(seed))
    out = [arena.observation()]
    for action in actions:
        if arena.done:
            break
        arena.step(action)
        out.append(arena.observation())
    return np.stack(out)


@pytest.mark.parametrize("task", list(ROOM_TASKS))
def test_rendering_is_deterministic_for_a_seed_and_changes_with_it(task):
    a, b, c = frames(task, 7), frames(task, 7), frames(task, 8)
    assert a.shape[1:] == (90, 120) and a.dtype == np.uint8
    assert np.array_equal(a, b)
    assert not np.array_equal(a[0], c[0])
    assert a[0].std() > 5  # a picture, not a flat field


def test_walls_shrink_with_distance_and_floor_is_below_the_horizon():
    room = Room(
        np.array([(-5.0, -5.0), (5.0, -5.0), (5.0, 5.0), (-5.0, 5.0)]),
        wall_tone=200.0,
        floor_tone=100.0,
        ceiling_tone=230.0,
        ambient=1.0,
        light_direction=0.0,
    )
    caster = RayCaster(Camera())
    near = caster.render(room, (3.5, 0.0), 0.0)
    far = caster.render(room, (-3.5, 0.0), 0.0)
    assert caster.depth.shape == (120,)
    assert caster.depth[60] == pytest.approx(8.5, rel=1e-6)

    # The wall covers more rows from near than from far; the column through the centre shows it.
    def wall_rows(frame):
        column = frame[:, 60].astype(int)
        return int((np.abs(column - column[45]) < 3).sum())

    assert wall_rows(near) > wall_rows(far)


def test_collision_costs_one_and_keeps_the_pose():
    arena = RoomArena("flag")
    arena.reset(np.random.default_rng(0))
    # Put the agent right against the first wall, facing it.
    room = arena.room
    a, normal = room.vertices[0] + 0.5 * (room.vertices[1] - room.vertices[0]), room.normals[0]
    arena.position = a + 0.25 * normal
    arena.heading = math.atan2(-normal[1], -normal[0])
    arena.flag = arena.position + 3.0 * normal  # far from the wall, not reached
    before = arena.position.copy()
    reward, terminated, _ = arena.step(RoomAction.FORWARD)
    assert reward == REWARD_COLLISION and not terminated
    assert np.array_equal(arena.position, before) and arena.collisions == 1
    reward, _, _ = arena.step(RoomAction.BACK)
    assert reward == 0.0 and np.linalg.norm(arena.position - before) == pytest.approx(0.05)


def test_reaching_the_flag_pays_ten_and_ends():
    arena = RoomArena("flag")
    arena.reset(np.random.default_rng(1))
    arena.position = arena.flag - np.array([0.55, 0.0])
    arena.heading = 0.0
    reward, terminated, truncated = arena.step(RoomAction.FORWARD)
    assert (reward, terminated, truncated) == (REWARD_TARGET, True, False)
    assert arena.outcome == Outcome.SUCCESS


def test_time_limit_truncates_with_outcome_time():
    arena = RoomArena("flag", max_frames=5)
    arena.reset(np.random.default_rng(2))
    results = [arena.step(RoomAction.TURN_LEFT) for _ in range(5)]
    assert results[-1] == (0.0, False, True) and arena.outcome == Outcome.TIME


def test_leaving_the_line_fails():
    arena = RoomArena("line")
    arena.reset(np.random.default_rng(3))
    assert arena.heading == pytest.approx(math.atan2(*(arena.line[1] - arena.line[0])[::-1]))
    for _ in range(30):  # 90 degrees to the left of the line
        arena.step(RoomAction.TURN_LEFT)
    outcome = None
    for _ in range(20):
        _, terminated, _ = arena.step(RoomAction.FORWARD)
        if terminated:
            outcome = arena.outcome
            break
    assert outcome == Outcome.LEFT_LINE
    assert arena.frames <= 30 + math.ceil((LINE_FAIL_DISTANCE + 0.1) / 0.1) + 1


def test_the_wrong_object_fails():
    arena = RoomArena("object")
    arena.reset(np.random.default_rng(4))
    arena.position = arena.decoy - np.array([0.8, 0.0])
    arena.heading = 0.0
    rewards = []
    while not arena.done:
        rewards.append(arena.step(RoomAction.FORWARD)[0])
    assert arena.outcome == Outcome.WRONG_OBJECT
    assert sum(rewards) == 0.0


def test_an_eaten_disk_reappears_elsewhere():
    arena = RoomArena("disks")
    arena.reset(np.random.default_rng(5))
    disk = arena.disks[0].copy()
    arena.position = disk - np.array([0.45, 0.0])
    arena.heading = 0.0
    reward, terminated, _ = arena.step(RoomAction.FORWARD)
    assert reward == REWARD_TARGET and not terminated and arena.disks_eaten == 1
    assert len(arena.disks) == 4
    assert all(np.linalg.norm(d - disk) > 1e-9 for d in arena.disks)


@pytest.mark.parametrize("bad", [4, -1, math.nan, 0.5, "forward"])
def test_bad_actions_are_refused(bad):
    arena = RoomArena("flag")
    arena.reset(np.random.default_rng(0))
    pose = (arena.position.copy(), arena.heading)
    with pytest.raises(ValueError, match="action"):
        arena.step(bad)
    assert np.array_equal(arena.position, pose[0]) and arena.heading == pose[1] and arena.frames == 0


def test_unknown_task_is_refused():
    with pytest.raises(ValueError, match="unknown room task"):
        RoomArena("maze")


@pytest.mark.parametrize("task", ["flag", "line", "object"])
@pytest.mark.parametrize("memoryless", [False, True])
def test_teachers_solve_their_tasks(task, memoryless):
    arena = RoomArena(task)
    teacher = RoomTeacher(arena, memoryless=memoryless)
    successes = 0
    rounds = 8
    for seed in range(rounds):
        arena.reset(np.random.default_rng(100 + seed))
        while not arena.done:
            action = teacher.act(None)
            assert action in (0, 1, 2)  # the teacher never goes back
            arena.step(action)
        successes += arena.outcome == Outcome.SUCCESS
        if not memoryless:
            assert arena.collisions == 0
    assert successes >= (rounds if not memoryless else rounds - 2)


def test_disk_teacher_eats_disks():
    arena = RoomArena("disks", max_frames=300)
    teacher = RoomTeacher(arena)
    arena.reset(np.random.default_rng(9))
    while not arena.done:
        arena.step(teacher.act(None))
    assert arena.disks_eaten >= 4


def test_teacher_walks_within_its_aim_tolerance_and_refuses_a_bad_one():
    arena = RoomArena("flag")
    arena.reset(np.random.default_rng(11))
    d = arena.flag - arena.position
    arena.heading = math.atan2(d[1], d[0]) - math.radians(2.0)  # the flag 2 degrees to the left
    assert RoomTeacher(arena).act(None) == RoomAction.FORWARD  # within the default 3 degrees (one turn)
    assert RoomTeacher(arena, aim_tolerance_deg=1.5).act(None) == RoomAction.TURN_LEFT
    for bad in (0, -1.0, float("nan"), 90, "3"):
        with pytest.raises(ValueError, match="aim_tolerance_deg must be a number in"):
            RoomTeacher(arena, aim_tolerance_deg=bad)


def test_memoryless_teacher_searches_when_the_flag_is_behind():
    arena = RoomArena("flag")
    arena.reset(np.random.default_rng(11))
    d = arena.flag - arena.position
    arena.heading = math.atan2(d[1], d[0]) + math.pi - 0.3  # the flag behind, slightly to the right
    assert RoomTeacher(arena, memoryless=True).act(None) == RoomAction.TURN_LEFT
    assert RoomTeacher(arena).act(None) == RoomAction.TURN_RIGHT  # the oracle takes the short way
