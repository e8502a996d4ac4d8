"""Hand-coded HFO players in HFO's high-level actions (``sim.highlevel``): they decide MOVE, SHOOT,
DRIBBLE, ... from their own low-level feature vector, and the seat's controller plays each as
low-level commands (in the real HFO, HFO's own agent2d behaviours play it: ``sim.reference.driver``).

- ``ScriptedHighLevel``: shoots when the ball is kickable within ``shoot_distance`` of the goal,
  dribbles when it is kickable farther out, moves otherwise.
- ``RandomHighLevel``: HFO's ``example/high_level_random_agent.py``: with the ball kickable SHOOT or
  DRIBBLE with even odds, else MOVE.
- ``UniformHighLevel``: any action of the seat's ``discrete_actions`` with even odds, every cycle (the
  random policy of a ``Discrete`` high-level env).
"""

from __future__ import annotations

import math

import numpy as np

from sim import features as F
from sim.geometry import PITCH
from sim.highlevel import DRIBBLE, MOVE, SHOOT, HighLevelAction, HighLevelPolicy, View, discrete_actions


class ScriptedHighLevel(HighLevelPolicy):
    """SHOOT when kickable within ``shoot_distance`` of the goal centre, DRIBBLE when kickable
    farther out, MOVE without the ball."""

    name = "highlevel-scripted"
    shoot_distance = 20.0

    def decide(self, observation: np.ndarray) -> HighLevelAction:
        if observation[F.KICKABLE] <= 0:
            return MOVE
        position = View(observation, self.spec).position
        close = math.hypot(PITCH.half_length - position[0], position[1]) < self.shoot_distance
        return SHOOT if close else DRIBBLE


class RandomHighLevel(HighLevelPolicy):
    """HFO's high-level random agent: SHOOT or DRIBBLE (even odds) with the ball, MOVE without."""

    name = "highlevel-random"

    def reset(self, spec=None, seed=None):
        super().reset(spec, seed)
        self.rng = np.random.default_rng(seed)

    def decide(self, observation: np.ndarray) -> HighLevelAction:
        if observation[F.KICKABLE] <= 0:
            return MOVE
        return SHOOT if self.rng.random() < 0.5 else DRIBBLE


class UniformHighLevel(HighLevelPolicy):
    """Every cycle one of the seat's ``discrete_actions``, all equally likely."""

    name = "highlevel-uniform"

    def reset(self, spec=None, seed=None):
        super().reset(spec, seed)
        self.rng = np.random.default_rng(seed)
        self.choices = discrete_actions(spec)

    def decide(self, observation: np.ndarray) -> HighLevelAction:
        return self.choices[int(self.rng.integers(len(self.choices)))]
