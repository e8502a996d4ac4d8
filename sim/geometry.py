"""The pitch in one place: every length that the physics, the referee, the feature vectors, the
teachers and the renderers use, derived from ``ServerParams``' geometry fields.

The pitch is rcssserver's and cannot be changed: ``ServerParams`` refuses any other value of the
fields in ``FIXED_FIELDS`` (rcssserver fixes them too, but for the goal width, and HFO's feature
vectors, their normalisers and the teachers that decode them, in process or over the network, assume
them). ``PITCH`` is that geometry; ``sim.features`` (landmarks, normalisers), ``sim.perception``
(its compiled kernel reads them as constants), ``sim.hfo`` (trial placement), ``sim.hfo_v0``
(shaped reward) and ``teachers.hfo`` read it; the physics (``sim.world``'s posts), the referee and
the renderers (``sim.render``, ``league.replay``) read the same fields from their ``ServerParams``,
the renderers through ``Geometry.of(params)``, which also follows the goal depth. To allow
another pitch, the readers of ``PITCH`` would take a ``Geometry`` instead, and the network protocol
would have to send it to remote players.

HFO's fractions of the pitch are written as exact ratios (``2 * pitch_width / 5``, not
``0.4 * pitch_width``): 0.4 has no exact binary form, the ratio rounds to the nearest double.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim.params import FIXED_FIELDS, ServerParams

__all__ = ["FIXED_FIELDS", "Geometry", "PITCH"]


@dataclass(frozen=True)
class Geometry:
    """Lengths in metres, in the frame of a team attacking the goal at ``x = +half_length``."""

    half_length: float  #: the goal lines are at x = +-half_length
    half_width: float  #: the touch lines are at y = +-half_width
    goal_half_width: float  #: the goal posts are at y = +-goal_half_width
    goal_depth: float
    penalty_box_x: float  #: the front line of the penalty box of the attacked goal
    penalty_box_half_width: float
    #: rcssserver's CENTER_CIRCLE_R, GOAL_AREA_LENGTH and half its GOAL_AREA_WIDTH (drawn only)
    centre_circle_radius: float
    goal_area_length: float
    goal_area_half_width: float
    #: HFO's normaliser for proximities (``maxHFODist``): the diagonal of half a pitch
    max_distance: float
    #: HFO's normalisers of the edge proximities: 1.1 x half the length (left and right edges),
    #: 1.05 x the width (top and bottom edges)
    edge_max_x: float
    edge_max_y: float
    #: HFO's trial placement (``HFORef::resetField``, rcssserver ``src/referee.cpp``): each offense
    #: player starts in a square cell of side ``offense_cell`` whose corner is ``offense_cell`` times
    #: one of ``offense_cells`` (shuffled every trial) from the ball, clipped to
    #: ``offense_x_min <= x <= half_length`` and ``|y| <= placement_half_width``; the one on the ball
    #: ``on_ball_offset`` behind it; defenders but the goalie at ``defense_x_min <= x <= half_length``,
    #: ``|y| <= placement_half_width``
    offense_cell: float
    offense_cells: tuple[tuple[int, int], ...]
    on_ball_offset: float
    offense_x_min: float
    defense_x_min: float
    placement_half_width: float

    @classmethod
    def of(cls, params: ServerParams) -> Geometry:
        half_length, half_width = params.pitch_length / 2, params.pitch_width / 2
        return cls(
            half_length=half_length,
            half_width=half_width,
            goal_half_width=params.goal_width / 2,
            goal_depth=params.goal_depth,
            penalty_box_x=half_length - params.penalty_area_length,
            penalty_box_half_width=params.penalty_area_width / 2,
            centre_circle_radius=9.15,
            goal_area_length=5.5,
            goal_area_half_width=9.16,
            max_distance=math.hypot(half_length, params.pitch_width),
            edge_max_x=11 * half_length / 10,
            edge_max_y=21 * params.pitch_width / 20,
            offense_cell=params.pitch_length / 10,
            offense_cells=((-1, -1), (-1, 1), (1, 1), (1, -1), (0, 2), (0, -2), (-2, -2), (-2, 2), (2, 2), (2, -2)),
            on_ball_offset=0.1,
            offense_x_min=-0.1,
            defense_x_min=2 * params.pitch_length / 5,
            placement_half_width=2 * params.pitch_width / 5,
        )

    @property
    def landmarks(self) -> tuple[tuple[str, float, float], ...]:
        """HFO's eleven landmarks of the low-level features, as (name, x, y), in feature order."""
        x, y = self.half_length, self.half_width
        box_x, box_y, post_y = self.penalty_box_x, self.penalty_box_half_width, self.goal_half_width
        return (
            ("goal centre", x, 0.0),
            ("goal post top", x, -post_y),
            ("goal post bottom", x, post_y),
            ("penalty box centre", box_x, 0.0),
            ("penalty box top", box_x, -box_y),
            ("penalty box bottom", box_x, box_y),
            ("pitch centre", 0.0, 0.0),
            ("corner top left", 0.0, -y),
            ("corner top right", x, -y),
            ("corner bottom right", x, y),
            ("corner bottom left", 0.0, y),
        )


#: rcssserver's pitch: the only geometry ``ServerParams`` accepts
PITCH = Geometry.of(ServerParams())
