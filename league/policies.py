"""One way for every command to turn a name into a policy."""

from __future__ import annotations

from pathlib import Path

import teachers
from sim.params import ConfigError
from sim.policy import Policy


def resolve_policy(name: str) -> Policy:
    """A checkpoint path (an existing file or ``*.pt``, loaded with ``agents.hfo.policy.load_policy``)
    or a built-in / ``module:Class`` policy name (``teachers.make``). Raises ``ConfigError`` naming
    the problem."""
    if name.endswith(".pt") or Path(name).is_file():
        from agents.hfo.policy import load_policy  # torch is imported only when a checkpoint is asked for

        return load_policy(name)
    try:
        return teachers.make(name)
    except ValueError as error:
        raise ConfigError(f"{error} (or give a checkpoint file)") from error
