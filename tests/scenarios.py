"""Games whose state a test sets exactly: ``scenario`` builds a deterministic, full-state game,
``place`` puts the ball and the players where the test needs them."""

from __future__ import annotations

import numpy as np

from sim.hfo import HFOConfig, HFOGame


def scenario(offense: int = 1, defense: int = 0, **config) -> HFOGame:
    """A deterministic game whose state the test then sets exactly."""
    config = {"start_noops": 0, **config}  # a state set by hand, not the start of an HFO trial
    game = HFOGame(HFOConfig(offense=offense, defense=defense, deterministic=True, fullstate=True, **config))
    game.reset(seed=0)
    return game


def place(game: HFOGame, ball, players, angles=None, ball_velocity=(0.0, 0.0)):
    angles = [0.0] * len(players) if angles is None else angles
    game.world.set_state(np.array(ball, float), np.array(ball_velocity, float), np.array(players, float), angles)
    game.perception.reset()
    game.perception.update(game.world)
    game.referee.start(game.world.position[0])
