"""rcssserver's command log (``.rcl``): every message a client sent, and the referee's calls.

One line per message (rcssserver ``src/logger.cpp``, text log): ``T,S<TAB>Recv NAME: (cmd args)...``
for a client's commands received at cycle ``T`` (stoppage sub-cycle ``S``), where ``NAME`` is
``TEAM_UNUM`` for a player (``base_left_11``) or ``Coach``; and ``T,S<TAB>(referee MESSAGE)`` for the
referees (play modes, and HFO's ``IN_GAME-L11``, ``GOAL-11``, ``OUT_OF_TIME``, ...).

A body command received during cycle ``T`` is executed by the step from ``T`` to ``T + 1``: its effect
is in the game log's show ``T + 1``. A player with no body command this cycle is sent ``(turn 0)`` by
librcsc, which the server executes as a turn by nothing.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

#: the server's body commands (at most one executes per player and cycle) and their arguments
BODY_COMMANDS = ("dash", "turn", "kick", "tackle", "catch", "move")
_LINE = re.compile(r"^(\d+),(\d+)\t(.*)$")


def _top_level(message: str) -> list[str]:
    """The top-level parenthesised parts of a message: ``(dash 100)(ear (off opp))`` gives
    ``["dash 100", "ear (off opp)"]``."""
    parts, depth, start = [], 0, 0
    for index, char in enumerate(message):
        if char == "(":
            if depth == 0:
                start = index + 1
            depth += 1
        elif char == ")" and depth:
            depth -= 1
            if depth == 0:
                parts.append(message[start:index])
    return parts


@dataclass(frozen=True)
class Command:
    """One command a player sent."""

    cycle: int
    stoppage: int
    team: str  #: the client's team name (``base_left``)
    unum: int
    name: str  #: ``dash``, ``turn``, ``turn_neck``, ``kick``, ...
    args: tuple[str, ...]

    @property
    def body(self) -> bool:
        return self.name in BODY_COMMANDS

    def numbers(self) -> tuple[float, ...]:
        """The numeric arguments (``(tackle 30 off)`` gives ``(30.0,)``)."""
        values = []
        for arg in self.args:
            try:
                values.append(float(arg))
            except ValueError:
                continue
        return tuple(values)


@dataclass
class CommandLog:
    """A parsed ``.rcl``."""

    commands: list[Command] = field(default_factory=list)
    referee: list[tuple[int, int, str]] = field(default_factory=list)  #: (cycle, stoppage, message)
    coach: list[tuple[int, int, str]] = field(default_factory=list)  #: the trainer's commands

    def body_commands(self, team: str, unum: int, *, stoppage: bool = False) -> dict[int, Command]:
        """Each cycle's body command of one player (the last one it sent that cycle; rcssserver keeps
        one body command per cycle). Commands sent during stoppages (before kick-off) are left out
        unless asked for."""
        out: dict[int, Command] = {}
        for command in self.commands:
            if command.team == team and command.unum == unum and command.body and (stoppage or command.stoppage == 0):
                out[command.cycle] = command
        return out

    def referee_at(self, cycle: int) -> list[str]:
        return [message for time, stop, message in self.referee if time == cycle]


def parse_rcl(path: str | Path) -> CommandLog:
    """Parse a command log file (plain or ``.gz``)."""
    from sim.reference.rcg import read_log_text

    return parse_rcl_text(read_log_text(path))


def parse_rcl_text(text: str) -> CommandLog:
    log = CommandLog()
    for line in text.splitlines():
        match = _LINE.match(line)
        if match is None:
            continue
        cycle, stoppage, body = int(match.group(1)), int(match.group(2)), match.group(3)
        if body.startswith("(referee "):
            log.referee.append((cycle, stoppage, body[len("(referee ") : -1].strip()))
            continue
        if not body.startswith("Recv "):
            continue
        sender, _, message = body[5:].partition(": ")
        if sender == "Coach" or sender.startswith("Coach"):
            log.coach.append((cycle, stoppage, message))
            continue
        team, _, unum = sender.rpartition("_")
        if not unum.isdigit():
            continue
        for part in _top_level(message):
            if not part.strip():
                continue
            name, *args = part.split()
            log.commands.append(Command(cycle, stoppage, team, int(unum), name, tuple(args)))
    return log
