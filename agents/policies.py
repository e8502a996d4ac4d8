"""The one policy registry: every command turns a policy spec into a policy here.

A spec is one of

- a registered name (``teachers.BUILTIN`` for HFO seats: teacher, offense, goalie, simple_goalie,
  defender, random, and in HFO's high-level actions highlevel-scripted, highlevel-random,
  highlevel-uniform; ``teachers.ARENA_TEACHERS`` for arena seats: grid-teacher, room-teacher,
  room-teacher-memoryless, each built on the arena it reads);
- a checkpoint file (``*.pt`` or any existing file), loaded with ``agents.hfo.policy.load_policy``
  (the format of ``agents.hfo.checkpoint``): an HFO policy;
- ``module:Class``, called with no arguments (``teachers:Teacher``).

``teachers`` owns the names (it cannot know checkpoints: agents build on teachers), this module adds
checkpoints. Anything else raises one ``ConfigError`` that lists the known names.
"""

from __future__ import annotations

from pathlib import Path

import teachers
from sim.params import ConfigError
from sim.policy import Policy

#: what a ``--policy`` option takes, for its help text
SPEC_HELP = f"a name ({teachers.known_names()}), a checkpoint file (.pt) or module:Class"


def _is_checkpoint(spec: str) -> bool:
    return spec.endswith(".pt") or Path(spec).is_file()


def seat_kind(spec: str) -> str:
    """Which seats the spec can play: ``"hfo"`` (an HFO teacher or a checkpoint), ``"arena"`` (an
    arena teacher, which needs the arena to be built) or ``"any"`` (``module:Class``). An unknown
    name raises ``ConfigError`` listing the known ones."""
    if spec in teachers.BUILTIN:
        return "hfo"
    if spec in teachers.ARENA_TEACHERS:
        return "arena"
    if _is_checkpoint(spec):
        return "hfo"
    if ":" in spec:
        return "any"
    raise ConfigError(
        f"unknown policy {spec!r}; known: {teachers.known_names()}; a checkpoint file (.pt); or module:Class"
    )


def resolve_policy(spec: str, *, arena=None, name: str | None = None) -> Policy:
    """The policy a spec names (see the module docstring). ``arena``: the arena (an engine or its
    Gymnasium env) an arena seat plays in, which an arena teacher reads; None for an HFO seat.
    ``name`` renames a checkpoint's policy (default: the name in its header). Raises ``ConfigError``
    naming the problem: an unknown name, a broken checkpoint, a policy for the other kind of seat."""
    kind = seat_kind(spec)
    if kind == "hfo" and spec not in teachers.BUILTIN:
        if arena is not None:
            arena_names = ", ".join(teachers.ARENA_TEACHERS)
            raise ConfigError(
                f"checkpoint {spec!r} is an HFO policy; an arena seat takes {arena_names} or module:Class"
            )
        from agents.hfo.policy import load_policy  # torch is imported only when a checkpoint is asked for

        return load_policy(spec, name=name)
    return teachers.make(spec, arena=arena)


__all__ = ["SPEC_HELP", "resolve_policy", "seat_kind"]
