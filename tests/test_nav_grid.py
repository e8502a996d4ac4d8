"""The grid arena: numbering, rewards, borders, step limit, the shortest-path teacher."""

import math

import numpy as np
import pytest

from sim.arenas.grid import GridAction, GridWorld, number_image
from teachers.navigation import GridTeacher


def test_numbering_starts_bottom_left_row_by_row():
    world = GridWorld(5)
    assert world.cell_number((0, 0)) == 1
    assert world.cell_number((4, 0)) == 5
    assert world.cell_number((0, 1)) == 6
    assert world.cell_number((4, 4)) == 25
    assert world.cell_position(24) == (3, 4)


def test_default_layout_gives_the_thesis_shortest_path_on_30x30():
    assert GridWorld(30).shortest_path_length() == 57


def test_cells_look_different_and_are_deterministic():
    images = {n: number_image(n) for n in (1, 7, 17, 71, 900)}
    assert all(im.shape == (84, 84) and im.dtype == np.uint8 for im in images.values())
    keys = {im.tobytes() for im in images.values()}
    assert len(keys) == len(images)
    assert np.array_equal(number_image(17), number_image(17))


def test_off_grid_move_costs_one_and_keeps_position():
    world = GridWorld(5, start=1, target=25)
    for action in (GridAction.DOWN, GridAction.LEFT):
        reward, terminated, truncated = world.step(action)
        assert (reward, terminated, truncated) == (-1.0, False, False)
        assert world.position == (0, 0)
    world.reset(start=25 - 1, target=1)  # top row, column 3
    assert world.step(GridAction.UP)[0] == -1.0
    assert world.position == (3, 4)
    world.step(GridAction.RIGHT)
    assert world.step(GridAction.RIGHT)[0] == -1.0
    assert world.position == (4, 4)


def test_target_gives_plus_one_and_ends_ordinary_moves_give_zero():
    world = GridWorld(5, start=1, target=3)
    assert world.step(GridAction.RIGHT) == (0.0, False, False)
    assert world.step(GridAction.RIGHT) == (1.0, True, False)
    with pytest.raises(RuntimeError):
        world.step(GridAction.RIGHT)


def test_step_limit_truncates():
    world = GridWorld(5, max_steps=3)
    outcomes = [world.step(GridAction.LEFT) for _ in range(3)]
    assert outcomes[-1] == (-1.0, False, True)


@pytest.mark.parametrize("bad", [4, -1, math.nan, 1.5, "up", None, np.array([0, 1]), True])
def test_bad_actions_are_refused_with_a_clear_error(bad):
    world = GridWorld(5)
    with pytest.raises(ValueError, match="action"):
        world.step(bad)
    assert world.position == (0, 0) and world.steps == 0


def test_bad_configuration_is_refused():
    with pytest.raises(ValueError, match="size"):
        GridWorld(1)
    with pytest.raises(ValueError, match="target"):
        GridWorld(5, target=26)
    with pytest.raises(ValueError, match="same cell"):
        GridWorld(5, start=3, target=3)


@pytest.mark.parametrize("size", [3, 5, 7])
def test_teacher_reaches_every_target_on_a_shortest_path(size):
    world = GridWorld(size, max_steps=10 * size)
    teacher = GridTeacher(world)
    rng = np.random.default_rng(size)
    for target in range(1, size * size + 1):
        start = int(rng.integers(1, size * size + 1))
        if start == target:
            continue
        world.reset(start=start, target=target)
        rewards = []
        while not world.done:
            rewards.append(world.step(teacher.act(world.observation()))[0])
        assert world.cell == target
        assert len(rewards) == world.shortest_path_length(start, target)
        assert rewards[-1] == 1.0 and all(r == 0.0 for r in rewards[:-1])
