"""Hand-coded policies: demonstrators and opponents, for HFO and for the navigation arenas.

The names of this package's policies are registered here, once: ``BUILTIN`` (HFO seats) and
``ARENA_TEACHERS`` (arena seats: each is built on the arena whose state it reads). ``make(name)``
builds one by name or from ``module:Class``; ``agents.policies.resolve_policy``, which every command
uses, adds checkpoint files on top. Importing the package registers the Gymnasium ids
(``teachers.envs``).
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable

from sim.params import ConfigError
from sim.policy import Policy
from teachers import envs  # noqa: F401 - registers the touchline/* Gymnasium ids
from teachers.goalie import Agent2dGoalie
from teachers.hfo import Defender, Goalie, RandomPolicy, StrongOffense, ThesisTeacher
from teachers.highlevel import RandomHighLevel, ScriptedHighLevel, UniformHighLevel
from teachers.navigation import GridTeacher, RoomTeacher

#: The thesis teacher under the name the CLI examples use.
Teacher = ThesisTeacher

#: HFO seats: name -> factory
BUILTIN: dict[str, Callable[[], Policy]] = {
    "teacher": ThesisTeacher,
    "offense": StrongOffense,
    "goalie": Agent2dGoalie,
    "simple_goalie": Goalie,
    "defender": Defender,
    "random": RandomPolicy,
    # in HFO's high-level actions (sim.highlevel): the seat's controller plays them
    "highlevel-scripted": ScriptedHighLevel,
    "highlevel-random": RandomHighLevel,
    "highlevel-uniform": UniformHighLevel,
}

#: arena seats: name -> factory of the arena (an engine or its Gymnasium env) the teacher reads
ARENA_TEACHERS: dict[str, Callable[[object], Policy]] = {
    "grid-teacher": GridTeacher,
    "room-teacher": RoomTeacher,
    "room-teacher-memoryless": lambda arena: RoomTeacher(arena, memoryless=True),
}


def known_names() -> str:
    """The registered names, for error messages and ``--help``."""
    return f"{', '.join(BUILTIN)} (HFO); {', '.join(ARENA_TEACHERS)} (arenas)"


def make(name: str, arena=None) -> Policy:
    """A policy from a registered name or from ``module:Class`` (e.g. ``teachers:Teacher``; called
    with no arguments). An arena teacher needs ``arena``, the arena it reads; an HFO teacher refuses
    one. Raises ``ConfigError`` naming the problem (an unknown name: listing the names)."""
    if name in BUILTIN:
        if arena is not None:
            raise ConfigError(
                f"{name!r} plays HFO seats, not arena seats (arena teachers: {', '.join(ARENA_TEACHERS)})"
            )
        return BUILTIN[name]()
    if name in ARENA_TEACHERS:
        if arena is None:
            raise ConfigError(
                f"{name!r} plays arena seats: it is built on the arena it reads (an arena session of "
                "touchline serve or touchline play)"
            )
        return ARENA_TEACHERS[name](arena)
    if ":" in name:
        module_name, _, attribute = name.partition(":")
        try:
            factory = getattr(importlib.import_module(module_name), attribute)
        except (ImportError, AttributeError) as error:
            raise ConfigError(f"cannot load policy {name!r}: {error}") from error
        if inspect.isclass(factory) and inspect.isabstract(factory):
            missing = ", ".join(sorted(factory.__abstractmethods__))
            raise ConfigError(f"{name!r} is not a policy: it does not implement {missing}")
        policy = factory()
        if not hasattr(policy, "act"):
            raise ConfigError(f"{name!r} is not a policy (it has no act method)")
        return policy
    raise ConfigError(f"unknown policy {name!r}; known: {known_names()}; or module:Class")


__all__ = [
    "ARENA_TEACHERS",
    "Agent2dGoalie",
    "BUILTIN",
    "Defender",
    "Goalie",
    "GridTeacher",
    "RandomPolicy",
    "RoomTeacher",
    "StrongOffense",
    "Teacher",
    "ThesisTeacher",
    "known_names",
    "make",
]
