"""Hand-coded policies: demonstrators and opponents. ``make(name)`` builds one by name."""

from __future__ import annotations

import importlib

from sim.policy import Policy
from teachers import envs  # noqa: F401 - registers touchline/HFO-v0
from teachers.hfo import Defender, Goalie, RandomPolicy, StrongOffense, ThesisTeacher

#: The thesis teacher under the name the CLI examples use.
Teacher = ThesisTeacher

BUILTIN = {
    "teacher": ThesisTeacher,
    "offense": StrongOffense,
    "goalie": Goalie,
    "defender": Defender,
    "random": RandomPolicy,
}


def make(name: str) -> Policy:
    """A policy from a built-in name (``teacher``, ``offense``, ``goalie``, ``defender``, ``random``)
    or from ``module:Class`` (e.g. ``teachers:Teacher``). Unknown names raise ``ValueError`` naming
    the choices."""
    if name in BUILTIN:
        return BUILTIN[name]()
    if ":" in name:
        module_name, _, attribute = name.partition(":")
        try:
            factory = getattr(importlib.import_module(module_name), attribute)
        except (ImportError, AttributeError) as error:
            raise ValueError(f"cannot load policy {name!r}: {error}") from error
        policy = factory()
        if not hasattr(policy, "act"):
            raise ValueError(f"{name!r} is not a policy (it has no act method)")
        return policy
    raise ValueError(f"unknown policy {name!r}; built-in: {', '.join(BUILTIN)}, or module:Class")


__all__ = ["BUILTIN", "Defender", "Goalie", "RandomPolicy", "StrongOffense", "Teacher", "ThesisTeacher", "make"]
