"""The grid arena: an N x N board whose cells are shown as 84x84 grey images of their numbers.

Cells are numbered from 1 at the bottom-left, row by row (the thesis's numbering): on a 5 x 5 grid
the bottom row holds 1..5 and the top row 21..25. A position is ``(column, row)`` with row 0 at the
bottom. The agent sees only the picture of the number of the cell it stands on, so it has to learn
from pixels where it is.

``GridWorld`` is the engine; ``sim.arenas.envs.GridEnv`` is its Gymnasium view.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np

CELL_PIXELS = 84  #: side of a cell's picture, the Nature DQN input size
REWARD_TARGET = 1.0
REWARD_OFF_GRID = -1.0
REWARD_STEP = 0.0


class GridAction(IntEnum):
    UP = 0
    DOWN = 1
    LEFT = 2
    RIGHT = 3


#: (d_column, d_row) of each action; rows grow upwards
MOVES = np.array([(0, 1), (0, -1), (-1, 0), (1, 0)], dtype=np.int64)

# A 3x5 bitmap font for the digits 0..9 (1 = ink).
_GLYPHS = {
    "0": ("111", "101", "101", "101", "111"),
    "1": ("010", "110", "010", "010", "111"),
    "2": ("111", "001", "111", "100", "111"),
    "3": ("111", "001", "111", "001", "111"),
    "4": ("101", "101", "111", "001", "001"),
    "5": ("111", "100", "111", "001", "111"),
    "6": ("111", "100", "111", "101", "111"),
    "7": ("111", "001", "010", "010", "010"),
    "8": ("111", "101", "111", "101", "111"),
    "9": ("111", "101", "111", "001", "111"),
}
_GLYPH_BITMAPS = {d: np.array([[c == "1" for c in row] for row in g]) for d, g in _GLYPHS.items()}
BACKGROUND_LEVEL = 255
INK_LEVEL = 0


def number_image(number: int, size: int = CELL_PIXELS) -> np.ndarray:
    """The ``size`` x ``size`` uint8 picture of ``number``: black digits centred on white."""
    text = str(int(number))
    # Each glyph is 3 units wide with 1 unit between glyphs; the text fills at most 80% of the cell.
    units_wide = 4 * len(text) - 1
    scale = max(1, min(int(0.8 * size) // units_wide, int(0.6 * size) // 5))
    bitmap = np.zeros((5, units_wide), dtype=bool)
    for i, digit in enumerate(text):
        bitmap[:, 4 * i : 4 * i + 3] = _GLYPH_BITMAPS[digit]
    ink = np.kron(bitmap, np.ones((scale, scale), dtype=bool))
    image = np.full((size, size), BACKGROUND_LEVEL, dtype=np.uint8)
    top = (size - ink.shape[0]) // 2
    left = (size - ink.shape[1]) // 2
    image[top : top + ink.shape[0], left : left + ink.shape[1]][ink] = INK_LEVEL
    return image


class GridWorld:
    """An N x N grid with a start and a target cell, four moves and a step limit.

    Rewards: +1 on reaching the target (the round ends), -1 for a move off the grid (the position is
    kept), 0 otherwise. The round is truncated after ``max_steps`` moves.

    Defaults follow the thesis's layout as far as it is stated: the start is cell 1 (bottom-left) and
    the target is cell N*N - 1 (the top row, one from the right), which makes the shortest path on
    30 x 30 the 57 moves the thesis reports. ``max_steps`` defaults to ``8 * N``.
    """

    def __init__(
        self,
        size: int = 5,
        *,
        start: int | None = None,
        target: int | None = None,
        max_steps: int | None = None,
    ) -> None:
        if int(size) != size or size < 2:
            raise ValueError(f"grid size must be an integer >= 2, got {size!r}")
        self.size = int(size)
        self.start_cell = self._checked_cell(1 if start is None else start, "start")
        self.target_cell = self._checked_cell(self.size * self.size - 1 if target is None else target, "target")
        if self.start_cell == self.target_cell:
            raise ValueError(f"start and target are the same cell ({self.start_cell})")
        self.max_steps = 8 * self.size if max_steps is None else int(max_steps)
        if self.max_steps < 1:
            raise ValueError(f"max_steps must be >= 1, got {max_steps!r}")
        self._images: dict[int, np.ndarray] = {}
        self.reset()

    # -- cells ---------------------------------------------------------------------------------------
    @property
    def cells(self) -> int:
        return self.size * self.size

    def _checked_cell(self, cell: int, what: str) -> int:
        if int(cell) != cell or not 1 <= cell <= self.size * self.size:
            raise ValueError(f"{what} cell must be an integer in 1..{self.size * self.size}, got {cell!r}")
        return int(cell)

    def cell_number(self, position: tuple[int, int]) -> int:
        column, row = position
        return row * self.size + column + 1

    def cell_position(self, cell: int) -> tuple[int, int]:
        row, column = divmod(int(cell) - 1, self.size)
        return column, row

    def cell_image(self, cell: int) -> np.ndarray:
        """The (cached, read-only) 84x84 picture of ``cell``."""
        image = self._images.get(cell)
        if image is None:
            image = number_image(cell)
            image.setflags(write=False)
            self._images[cell] = image
        return image

    def shortest_path_length(self, start: int | None = None, target: int | None = None) -> int:
        a = self.cell_position(self.start_cell if start is None else start)
        b = self.cell_position(self.target_cell if target is None else target)
        return abs(a[0] - b[0]) + abs(a[1] - b[1])

    # -- dynamics ------------------------------------------------------------------------------------
    def reset(self, *, start: int | None = None, target: int | None = None) -> None:
        if start is not None:
            self.start_cell = self._checked_cell(start, "start")
        if target is not None:
            self.target_cell = self._checked_cell(target, "target")
        if self.start_cell == self.target_cell:
            raise ValueError(f"start and target are the same cell ({self.start_cell})")
        self.position = self.cell_position(self.start_cell)
        self.target = self.cell_position(self.target_cell)
        self.steps = 0
        self.done = False

    @property
    def cell(self) -> int:
        return self.cell_number(self.position)

    def observation(self) -> np.ndarray:
        return self.cell_image(self.cell)

    def step(self, action: int) -> tuple[float, bool, bool]:
        """Apply one move; returns ``(reward, terminated, truncated)``."""
        action = checked_action(action, len(GridAction))
        if self.done:
            raise RuntimeError("step() called on a finished round; call reset() first")
        d_column, d_row = MOVES[action]
        column, row = self.position[0] + int(d_column), self.position[1] + int(d_row)
        self.steps += 1
        if 0 <= column < self.size and 0 <= row < self.size:
            self.position = (column, row)
            reward = REWARD_TARGET if self.position == self.target else REWARD_STEP
        else:
            reward = REWARD_OFF_GRID
        terminated = self.position == self.target
        truncated = not terminated and self.steps >= self.max_steps
        self.done = terminated or truncated
        return reward, terminated, truncated


def checked_action(action, count: int) -> int:
    """``action`` as a Python int in ``0..count-1``, or a ValueError naming what was wrong."""
    if isinstance(action, np.ndarray):
        if action.size != 1:
            raise ValueError(f"action must be a single integer in 0..{count - 1}, got an array of shape {action.shape}")
        action = action.reshape(()).item()
    if isinstance(action, (bool, np.bool_)):
        raise ValueError(f"action must be an integer in 0..{count - 1}, got the boolean {action!r}")
    if isinstance(action, (float, np.floating)):
        if not np.isfinite(action) or action != int(action):
            raise ValueError(f"action must be an integer in 0..{count - 1}, got {action!r}")
        action = int(action)
    if not isinstance(action, (int, np.integer)):
        raise ValueError(f"action must be an integer in 0..{count - 1}, got {type(action).__name__} {action!r}")
    if not 0 <= int(action) < count:
        raise ValueError(f"action {int(action)} is out of range: valid actions are 0..{count - 1}")
    return int(action)
