"""The one interface that every decision maker implements: teachers, learned agents, remote seats.

A policy is told at the start of every trial who it plays (``SeatSpec``), then asked for one action
per cycle from that seat's observation. Policies that can decide for many trials at once (a torch
network) set ``batched = True`` and implement ``act_batch``; ``Policy.act_batch``'s default loops
over ``act`` for stateless policies. ``sim`` defines the interface so the server can call local
policies; ``teachers`` and ``agents`` implement it, and ``agents.policies`` builds one from a name.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from sim.actions import Action


@dataclass(frozen=True)
class SeatSpec:
    """What a policy learns about its seat at the start of a trial."""

    team: str  #: "offense" or "defense"
    unum: int  #: uniform number, 1-based; the goalie of the defense is unum 1
    goalie: bool
    teammates: int  #: other players of the same team
    opponents: int
    features: str = "low"  #: "low", "high" or "fullstate"
    observation_size: int = 0


class Policy(ABC):
    """Abstract base class: subclasses implement ``act``; ``reset`` and ``act_batch`` have defaults."""

    #: a short name used in tables and logs
    name: str = "policy"
    #: True: the policy decides for many trials at once and rollouts call ``act_batch`` once per cycle
    #: over all of them (one row per trial slot); False: rollouts copy it per slot and call ``act``
    batched: bool = False

    def reset(self, spec: SeatSpec | None = None, seed: int | None = None) -> None:
        """Called at the start of every trial (or arena round), before the first ``act``.
        Arena policies get ``spec=None``."""
        self.spec = spec

    @abstractmethod
    def act(self, observation: np.ndarray) -> Action:
        """The action for this cycle's observation: an ``Action`` for HFO seats (or anything
        ``sim.actions.sanitize`` reads), an int for arena seats."""

    def act_batch(self, observations: np.ndarray, starts: np.ndarray) -> np.ndarray:
        """Actions for many independent trials at once: ``observations`` is (n, size), ``starts``
        marks the trials whose first cycle this is. Returns an (n, 3) array of
        ``(type, power, direction)`` for HFO seats (an (n,) array of ints for arena policies).
        The default loops over ``act`` and so suits stateless policies only."""
        return np.array([self.act(observation) for observation in observations], dtype=np.float64)
