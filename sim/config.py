"""Configuration files into typed, frozen dataclasses: one loader for every config of the project.

A config is a dataclass whose annotations are the types its TOML values must have;
``from_mapping(cls, mapping, where)`` builds one from a parsed table and refuses, with a
``ConfigError`` that names ``where`` (the file and the table) and the key:

- keys the dataclass has no field for, and missing keys of fields without a default;
- values of the wrong type: ``bool`` takes only true/false; ``int`` only integers (not 2.0, not
  true) that fit in 64 bits; ``float`` integers or floats, finite; ``str`` strings; ``Path`` a
  string; ``tuple[X, ...]``, ``list[X]`` and a bare ``tuple`` a list (of X); ``dict`` a table; a
  nested dataclass a table, loaded the same way; ``list[Dataclass]`` an array of tables;
  ``X | Y`` either (``None`` only from Python, TOML has no null);
- values outside the range written in the field: ``ranged(0.94, "[0, 1]")`` (an interval with
  ``[`` ``]`` closed and ``(`` ``)`` open ends, or ``> a``, ``>= a``, ``< b``, ``<= b``). A
  dataclass also checks its ranges when built from Python by calling ``check_ranges`` in its
  ``__post_init__``.

Checks that relate several fields stay in the dataclass's ``__post_init__``; a ``ConfigError`` it
raises is reported under ``where`` too. ``load_toml(path, tables=...)`` reads a file and refuses
top-level tables it does not know (a misspelled ``[serv]``), naming the file.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import math
import numbers
import re
import tomllib
import types
import typing
from collections.abc import Iterable, Mapping
from pathlib import Path

INT64 = (-(2**63), 2**63 - 1)


class ConfigError(ValueError):
    """A configuration file or value that cannot be used; the message names the problem."""


# -- ranges -----------------------------------------------------------------------------------------
_INTERVAL = re.compile(r"^([\[(])\s*(\S+)\s*,\s*(\S+)\s*([\])])$")
_BOUND = re.compile(r"^(>=|>|<=|<)\s*(\S+)$")


@dataclasses.dataclass(frozen=True)
class Range:
    """An allowed range, parsed from its written form (``"[0, 1]"``, ``"(0, 360]"``, ``">= 0"``)."""

    text: str
    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    high_open: bool = False

    @classmethod
    def parse(cls, text: str) -> Range:
        interval, bound = _INTERVAL.match(text.strip()), _BOUND.match(text.strip())
        if interval:
            opening, low, high, closing = interval.groups()
            return cls(text, float(low), float(high), opening == "(", closing == ")")
        if bound:
            op, value = bound.groups()
            if op.startswith(">"):
                return cls(text, low=float(value), low_open=op == ">")
            return cls(text, high=float(value), high_open=op == "<")
        raise ValueError(f"not a range: {text!r} (write [a, b], (a, b], > a, >= a, < b or <= b)")

    def __contains__(self, value) -> bool:
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return bool(above and below)

    def describe(self) -> str:
        return f"in {self.text}" if self.text[0] in "[(" else self.text


def ranged(default, allowed: str, **field_options):
    """A dataclass field with a default and an allowed range (see ``Range``)."""
    return dataclasses.field(default=default, metadata={"range": Range.parse(allowed)}, **field_options)


def check_ranges(instance) -> list[str]:
    """Problems (``"key must be in [0, 1], got -5"``) of the fields of ``instance`` that have a range."""
    problems = []
    for f in dataclasses.fields(instance):
        allowed = f.metadata.get("range")
        value = getattr(instance, f.name)
        if allowed is not None and isinstance(value, numbers.Real) and value not in allowed:
            problems.append(f"{f.name} must be {allowed.describe()}, got {value!r}")
    return problems


# -- types ------------------------------------------------------------------------------------------
class _Mismatch(Exception):
    """A value that is not of the expected type; ``str()`` is what it must be."""


@functools.cache
def _hints(cls) -> dict:
    return typing.get_type_hints(cls)


def _describe(kind) -> str:
    origin, args = typing.get_origin(kind), typing.get_args(kind)
    if kind is bool:
        return "true or false"
    if kind is int:
        return "an integer"
    if kind is float:
        return "a number"
    if kind is str:
        return "a string"
    if kind is Path:
        return "a path (a string)"
    if kind in (dict, Mapping) or origin in (dict, Mapping) or dataclasses.is_dataclass(kind):
        return "a table"
    if kind in (tuple, list) or origin in (tuple, list):
        items = [a for a in args if a is not Ellipsis]
        return f"a list of {_plural(items[0])}" if items else "a list"
    if origin is typing.Literal:
        return "one of " + ", ".join(repr(a) for a in args)
    if origin in (types.UnionType, typing.Union):
        return " or ".join(_describe(a) for a in args if a is not type(None))
    return getattr(kind, "__name__", str(kind))


def _plural(kind) -> str:
    names = {bool: "true/false values", int: "integers", float: "numbers", str: "strings", Path: "paths"}
    return names.get(kind) or ("tables" if dataclasses.is_dataclass(kind) else _describe(kind))


def _convert(kind, value, where: str):
    """``value`` as ``kind``; raises ``_Mismatch`` (wrong type) or ``ConfigError`` (a nested table's problem)."""
    origin, args = typing.get_origin(kind), typing.get_args(kind)
    if kind is typing.Any:
        return value
    if origin in (types.UnionType, typing.Union):
        if value is None and type(None) in args:
            return None
        for alternative in (a for a in args if a is not type(None)):
            try:
                return _convert(alternative, value, where)
            except _Mismatch:
                continue
        raise _Mismatch(_describe(kind))
    if kind is bool:
        if not isinstance(value, bool):
            raise _Mismatch(_describe(kind))
        return value
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise _Mismatch(_describe(kind))
        if not INT64[0] <= value <= INT64[1]:
            raise _Mismatch("an integer that fits in 64 bits")
        return int(value)
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise _Mismatch(_describe(kind))
        if not math.isfinite(value):
            raise _Mismatch("a finite number")
        return float(value)
    if kind is str:
        if not isinstance(value, str):
            raise _Mismatch(_describe(kind))
        return value
    if kind is Path:
        if not isinstance(value, str | Path):
            raise _Mismatch(_describe(kind))
        return Path(value)
    if origin is typing.Literal:
        if value not in args or isinstance(value, bool) != any(isinstance(a, bool) for a in args):
            raise _Mismatch(_describe(kind))
        return value
    if dataclasses.is_dataclass(kind):
        if not isinstance(value, Mapping):
            raise _Mismatch(_describe(kind))
        return from_mapping(kind, value, where)
    if kind in (dict, Mapping) or origin in (dict, Mapping):
        if not isinstance(value, Mapping):
            raise _Mismatch(_describe(kind))
        if len(args) == 2:
            return {key: _element(args[1], item, f"{where} {key}") for key, item in value.items()}
        return dict(value)
    if kind in (tuple, list) or origin in (tuple, list):
        if isinstance(value, str | bytes | Mapping) or not isinstance(value, Iterable):
            raise _Mismatch(_describe(kind))
        items = [a for a in args if a is not Ellipsis]
        if len(items) > 1:
            raise TypeError(f"unsupported annotation {kind!r}: use tuple[X, ...]")
        converted = [_element(items[0], item, f"{where} {i + 1}") if items else item for i, item in enumerate(value)]
        return tuple(converted) if (origin or kind) is tuple else converted
    if isinstance(kind, type):
        if not isinstance(value, kind):
            raise _Mismatch(_describe(kind))
        return value
    raise TypeError(f"unsupported annotation {kind!r}")


def _element(kind, value, where: str):
    """One element of a list or table: a wrong type is reported at its position."""
    try:
        return _convert(kind, value, where)
    except _Mismatch as expected:
        raise ConfigError(f"{where}: must be {expected}, got {value!r}") from None


def _nested(where: str, key: str) -> str:
    """``file.toml`` + ``hfo`` -> ``file.toml [hfo]``; ``file.toml [a]`` + ``b`` -> ``file.toml [a.b]``."""
    return f"{where[:-1]}.{key}]" if where.endswith("]") else f"{where} [{key}]".strip()


# -- the loader -------------------------------------------------------------------------------------
T = typing.TypeVar("T")


def from_mapping(cls: type[T], mapping: Mapping, where: str) -> T:
    """Build the dataclass ``cls`` from a parsed table, checking keys, types and ranges.

    ``where`` names the table in messages, usually ``"path/to/file.toml [table]"``; nested tables
    are named below it (``[table.key]``), array elements by their position."""
    if not isinstance(mapping, Mapping):
        raise ConfigError(f"{where}: must be a table, got {mapping!r}")
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(mapping) - set(fields), key=str)
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {', '.join(map(str, unknown))} ({_known(unknown, fields)})")
    missing = [
        name
        for name, f in fields.items()
        if name not in mapping and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
    ]
    if missing:
        raise ConfigError(f"{where}: missing key(s) {', '.join(missing)}")
    hints = _hints(cls)
    values = {}
    for key, value in mapping.items():
        kind = hints[key]
        nested = {"table": _nested(where, key), "array": f"{where} [[{key}]]"}.get(_table_kind(kind), f"{where} {key}")
        try:
            converted = _convert(kind, value, nested)
        except _Mismatch as expected:
            raise ConfigError(f"{where} {key}: must be {expected}, got {value!r}") from None
        allowed = fields[key].metadata.get("range")
        if allowed is not None and isinstance(converted, numbers.Real) and converted not in allowed:
            raise ConfigError(f"{where} {key}: must be {allowed.describe()}, got {value!r}")
        values[key] = converted
    try:
        return cls(**values)
    except ConfigError as error:
        raise ConfigError(f"{where}: {error}") from None


def _known(unknown: list, fields: Iterable[str]) -> str:
    """The known keys, or for a long list the close matches of the unknown ones."""
    fields = sorted(fields)
    if len(fields) <= 24:
        return f"known: {', '.join(fields)}"
    close = [match for key in unknown for match in difflib.get_close_matches(str(key), fields, n=1)]
    return f"did you mean {', '.join(dict.fromkeys(close))}?" if close else f"{len(fields)} keys are known"


def _table_kind(kind) -> str | None:
    """ "table" for a nested dataclass, "array" for a list of them (TOML's [[key]]), else None."""
    origin = typing.get_origin(kind)
    if origin in (types.UnionType, typing.Union):
        return next(filter(None, map(_table_kind, typing.get_args(kind))), None)
    if origin in (list, tuple):
        return "array" if any(dataclasses.is_dataclass(a) for a in typing.get_args(kind)) else None
    return "table" if dataclasses.is_dataclass(kind) else None


def load_toml(path: str | Path, *, tables: Iterable[str] | None = None) -> dict:
    """A TOML file as a dict; with ``tables``, any other top-level key is refused (naming the file)."""
    path = Path(path)
    try:
        with path.open("rb") as handle:
            document = tomllib.load(handle)
    except FileNotFoundError as error:
        raise ConfigError(f"{path}: no such file") from error
    except IsADirectoryError as error:
        raise ConfigError(f"{path}: a directory, not a TOML file") from error
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: not valid TOML: {error}") from error
    except UnicodeDecodeError as error:
        raise ConfigError(f"{path}: not valid TOML: not UTF-8 text (byte {error.start}: {error.reason})") from error
    except PermissionError as error:
        raise ConfigError(f"{path}: cannot read it ({error.strerror})") from error
    if tables is not None:
        check_tables(document, tables, str(path))
    return document


def check_tables(document: Mapping, tables: Iterable[str], where: str) -> None:
    """Refuse top-level keys of ``document`` other than ``tables``."""
    known = sorted(tables)
    unknown = sorted(set(document) - set(known))
    if unknown:
        raise ConfigError(f"{where}: unknown table(s) {', '.join(unknown)} (known: {', '.join(known)})")


__all__ = ["ConfigError", "Range", "check_ranges", "check_tables", "from_mapping", "load_toml", "ranged"]
