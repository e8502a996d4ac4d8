"""Feature layouts (HFO's low-level and high-level sets) and their encodings.

The layout is a contract: docs/OBSERVATIONS.md tabulates it and tests pin it. Indices below are for
the low-level vector of length ``58 + 9T + 9O + 1`` (T teammates, O opponents).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.geometry import PITCH

# -- low level: fixed part (indices 0..57) --------------------------------------------------------
SELF_POSITION_VALID = 0
SELF_VELOCITY_VALID = 1
SELF_VELOCITY_ANGLE_SIN, SELF_VELOCITY_ANGLE_COS = 2, 3
SELF_SPEED = 4
SELF_BODY_SIN, SELF_BODY_COS = 5, 6
STAMINA = 7
FROZEN = 8
COLLIDING_BALL, COLLIDING_PLAYER, COLLIDING_POST = 9, 10, 11
KICKABLE = 12
#: landmarks as (name, x, y) in the observer's frame (attacking the goal at x = +half_length, see
#: sim.geometry): goal centre and posts, penalty box centre and corners, pitch centre, the half's corners
LANDMARKS = PITCH.landmarks
LANDMARK_START = 13  #: landmark k occupies 13 + 3k .. 13 + 3k + 2: angle sin, cos, proximity
GOAL_CENTRE, GOAL_POST_TOP, GOAL_POST_BOTTOM = (LANDMARK_START + 3 * k for k in range(3))
PITCH_CENTRE = LANDMARK_START + 3 * 6
OUT_OF_BOUNDS_START = LANDMARK_START + 3 * len(LANDMARKS)  #: 46..49: proximity to the left, right, top, bottom edges
BALL_POSITION_VALID = 50
BALL_ANGLE_SIN, BALL_ANGLE_COS, BALL_PROXIMITY = 51, 52, 53
BALL_VELOCITY_VALID = 54
BALL_SPEED = 55
BALL_VELOCITY_SIN, BALL_VELOCITY_COS = 56, 57
FIXED_SIZE = 58
PLAYER_FEATURES = 8  #: angle sin, cos, proximity; body sin, cos; speed; velocity angle sin, cos
#: offsets inside one player's 8 features
PLAYER_ANGLE_SIN, PLAYER_ANGLE_COS, PLAYER_PROXIMITY = 0, 1, 2
PLAYER_BODY_SIN, PLAYER_BODY_COS = 3, 4
PLAYER_SPEED = 5
PLAYER_VELOCITY_SIN, PLAYER_VELOCITY_COS = 6, 7

#: librcsc's margin inside the kickable area for the kickable flag (``SelfObject::updateBallInfo``)
KICKABLE_BUFFER = 0.055
SELF_SPEED_RANGE = (0.0, 0.46)
BALL_SPEED_RANGE = (0.0, 5.0)
PLAYER_SPEED_RANGE = (0.0, 0.75)
#: normalisers of the edge proximities: left and right (x), top and bottom (y)
OUT_OF_BOUNDS_X, OUT_OF_BOUNDS_Y = PITCH.edge_max_x, PITCH.edge_max_y


#: agent2d's uniform numbers in the order HFO fills the teams (HFO ``bin/Teams.py``, ``bin/Trainer.py``)
OFFENSE_ORDER = (11, 7, 8, 9, 10, 6, 3, 2, 4, 5)
DEFENSE_ORDER = (1, 2, 3, 4, 5, 6, 7, 8, 11, 9, 10)


def hfo_unums(offense: int, defense: int) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """The uniform numbers HFO's players wear, by Touchline seat, as the feature vectors give them
    (``unum / 100``): a team of n takes the first n of its order, seated by number (the goalie, 1,
    first), as HFO's trainer seats a team of agents."""
    return tuple(sorted(OFFENSE_ORDER[:offense])), tuple(sorted(DEFENSE_ORDER[:defense]))


def low_level_size(teammates: int, opponents: int) -> int:
    return FIXED_SIZE + 9 * teammates + 9 * opponents + 1


def high_level_size(teammates: int, opponents: int) -> int:
    return 10 + 6 * teammates + 3 * opponents + 2


@dataclass(frozen=True)
class LowLevelLayout:
    """Where each block of the low-level vector starts, for T teammates and O opponents."""

    teammates: int
    opponents: int

    @property
    def size(self) -> int:
        return low_level_size(self.teammates, self.opponents)

    def teammate(self, k: int) -> int:
        """Start of the k-th closest teammate's 8 features."""
        return FIXED_SIZE + PLAYER_FEATURES * k

    def opponent(self, k: int) -> int:
        return FIXED_SIZE + PLAYER_FEATURES * (self.teammates + k)

    def teammate_unum(self, k: int) -> int:
        return FIXED_SIZE + PLAYER_FEATURES * (self.teammates + self.opponents) + k

    def opponent_unum(self, k: int) -> int:
        return self.teammate_unum(self.teammates) + k

    @property
    def last_action_success(self) -> int:
        return self.size - 1

    def names(self) -> list[str]:
        """One descriptive name per index, for docs and debugging."""
        names = [
            "self position valid",
            "self velocity valid",
            "self velocity angle sin (body - velocity)",
            "self velocity angle cos (body - velocity)",
            "self speed",
            "self body angle sin (global)",
            "self body angle cos (global)",
            "stamina",
            "frozen",
            "colliding with ball",
            "colliding with player",
            "colliding with post",
            "ball kickable",
        ]
        for landmark, _, _ in LANDMARKS:
            names += [f"{landmark} angle sin", f"{landmark} angle cos", f"{landmark} proximity"]
        names += ["left edge proximity", "right edge proximity", "top edge proximity", "bottom edge proximity"]
        names += [
            "ball position valid",
            "ball angle sin",
            "ball angle cos",
            "ball proximity",
            "ball velocity valid",
            "ball speed",
            "ball velocity angle sin (global)",
            "ball velocity angle cos (global)",
        ]
        player_fields = [
            "angle sin",
            "angle cos",
            "proximity",
            "body angle sin",
            "body angle cos",
            "speed",
            "velocity angle sin",
            "velocity angle cos",
        ]
        for group, count in (("teammate", self.teammates), ("opponent", self.opponents)):
            for k in range(count):
                names += [f"{group} {k + 1} {field}" for field in player_fields]
        names += [f"teammate {k + 1} unum" for k in range(self.teammates)]
        names += [f"opponent {k + 1} unum" for k in range(self.opponents)]
        names.append("last action success possible")
        assert len(names) == self.size
        return names


# -- encodings -------------------------------------------------------------------------------------
MAX_DISTANCE = PITCH.max_distance  # HFO's maxHFODist: the diagonal of half a pitch, ~85.9 m


def proximity(distance, max_distance: float = MAX_DISTANCE):
    """HFO's proximity: 1 when here, -1 at max_distance or beyond."""
    return 2.0 * (1.0 - np.clip(np.asarray(distance) / max_distance, 0.0, 1.0)) - 1.0


def distance_from_proximity(value, max_distance: float = MAX_DISTANCE):
    """Inverse of ``proximity`` (exact below max_distance); plain arithmetic, so a float gives a float."""
    return (1.0 - (value + 1.0) / 2.0) * max_distance


def normalize(value, low: float, high: float):
    """Map [low, high] linearly to [-1, 1], clipping outside."""
    return np.clip(2.0 * (np.asarray(value) - low) / (high - low) - 1.0, -1.0, 1.0)


def denormalize(value, low: float, high: float):
    """Inverse of ``normalize`` inside [low, high]; plain arithmetic, so a float gives a float."""
    return low + (value + 1.0) * (high - low) / 2.0


def angle_of(sin_value: float, cos_value: float) -> float:
    """Degrees from a (sin, cos) pair."""
    return math.degrees(math.atan2(sin_value, cos_value))
