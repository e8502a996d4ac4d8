"""Tournament files for tests: ``write_tournament`` writes the TOML of league/tournament.py's format
from Python values, so a test states only what it varies::

    path = write_tournament(tmp_path / "t.toml", trials=6, seed=3, participants=[teacher, goalie])
"""

from __future__ import annotations

from pathlib import Path


def policy(name: str, *roles: str, source: str | None = None, **extra) -> dict:
    """A ``[[participant]]`` playing a built-in policy (``source``, default its name) in ``roles``."""
    return {"name": name, "policy": source or name, "roles": list(roles), **extra}


#: the two most used participants: the thesis teacher on offense, the goalie on defense
TEACHER = policy("teacher", "offense")
GOALIE = policy("goalie", "defense")


def _value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, str | Path):
        return '"' + str(value).replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    raise TypeError(f"no TOML for {value!r}")


def _table(header: str, values: dict) -> list[str]:
    return [header, *(f"{key} = {_value(value)}" for key, value in values.items()), ""]


def write_tournament(
    path: Path,
    *,
    name: str = "t",
    seed: int = 11,
    trials: int = 4,
    store: str = "t.sqlite",
    participants: list[dict] = (TEACHER, GOALIE),
    lineups: list[dict] = (),
    **tables: dict,
) -> Path:
    """Write a tournament file; ``tables`` are the other tables by name (``hfo``, ``execution``,
    ``remote``, ``learned``, ``server``, or ``tournament`` for more ``[tournament]`` keys)."""
    head = {"name": name, "seed": seed, "trials": trials, "store": store, **tables.pop("tournament", {})}
    lines = _table("[tournament]", head)
    for table, values in tables.items():
        lines += _table(f"[{table}]", values)
    for participant in participants:
        lines += _table("[[participant]]", participant)
    for lineup in lineups:
        lines += _table("[[lineup]]", lineup)
    path.write_text("\n".join(lines))
    return path
