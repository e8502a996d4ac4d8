"""The networks of the navigation agents and the frame conversions they share.

- ``ThesisCNN``: the thesis's CNN for first-person frames: 3 convolutions 20@7x9, 50@5x5, 70@4x5,
  each followed by ReLU and 2x2 max-pool, a fully connected layer of 500 ReLU units, and one logit
  per action (forward, turn left, turn right).
- ``NatureQNetwork`` (Mnih et al. 2015): 32@8x8 stride 4, 64@4x4 stride 2, 64@3x3 stride 1, FC 512,
  one output per action, on one 84x84 frame. DQN's Q network and the potential network of reward
  shaping.
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

ROOM_ACTIONS = 3  #: forward, turn left, turn right: RoomAction 0..2 (what the room teachers use)
FRAME = 84  #: side of the square frame the Nature network reads


def frames_tensor(frames: np.ndarray) -> torch.Tensor:
    """uint8 (n, h, w) -> float (n, 1, h, w) in [0, 1]; stacks of frames (n, k, h, w) keep their k channels."""
    x = torch.from_numpy(np.ascontiguousarray(frames)).float().div_(255.0)
    return x if x.dim() == 4 else x.unsqueeze(1)


_ROWS = (np.arange(FRAME) * 90 / FRAME).astype(np.int64)
_COLUMNS = (np.arange(FRAME) * 120 / FRAME).astype(np.int64)


def room_frames(frames: np.ndarray) -> np.ndarray:
    """Resize 120x90 room frames (n, 90, 120) to 84x84 by nearest neighbour."""
    return frames[:, _ROWS[:, None], _COLUMNS[None, :]]


class ThesisCNN(nn.Module):
    """``channels``: frames per input (1, the thesis's; more for a stack of past frames)."""

    def __init__(self, height: int = 90, width: int = 120, actions: int = ROOM_ACTIONS, channels: int = 1) -> None:
        super().__init__()
        self.features = nn.Sequential(
            nn.Conv2d(channels, 20, (7, 9)),
            nn.ReLU(),
            nn.MaxPool2d(2),
            nn.Conv2d(20, 50, (5, 5)),
            nn.ReLU(),
            nn.MaxPool2d(2),
            nn.Conv2d(50, 70, (4, 5)),
            nn.ReLU(),
            nn.MaxPool2d(2),
            nn.Flatten(),
        )
        with torch.no_grad():
            flat = self.features(torch.zeros(1, channels, height, width)).shape[1]
        self.head = nn.Sequential(nn.Linear(flat, 500), nn.ReLU(), nn.Linear(500, actions))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Logits; the softmax is in the loss (and in ``probabilities``)."""
        return self.head(self.features(x))

    @torch.no_grad()
    def probabilities(self, frames: np.ndarray) -> np.ndarray:
        return F.softmax(self(frames_tensor(frames)), dim=1).numpy()


class NatureQNetwork(nn.Module):
    def __init__(self, actions: int) -> None:
        super().__init__()
        self.net = nn.Sequential(
            nn.Conv2d(1, 32, 8, stride=4),
            nn.ReLU(),
            nn.Conv2d(32, 64, 4, stride=2),
            nn.ReLU(),
            nn.Conv2d(64, 64, 3, stride=1),
            nn.ReLU(),
            nn.Flatten(),
            nn.Linear(3136, 512),
            nn.ReLU(),
            nn.Linear(512, actions),
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x)
