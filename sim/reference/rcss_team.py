"""A Touchline team on the real rcssserver: each player a client of rcssserver's player protocol.

``RcssTeam`` plays one side of a match on rcssserver over UDP with any Touchline ``Team``
(``sim.match_game``). Each of its players has its own socket and speaks protocol version 15: it
joins with ``(init TEAM (version 15) [(goalie)])`` (the first, uniform number 1, as the goalie),
reads the server's ``sense_body``, ``see`` and ``hear`` messages, and in synchronous mode answers
each ``(think)`` with its command and ``(done)`` (``Stadium::doSendThink`` in ``src/stadium.cpp``
waits for every player's ``done`` before the next step).

What each player knows is built from its own messages only, in its team's frame (own goal at
``x = -52.5``):

- **itself**: the flags and goals it sees (names and places as rcssserver's ``src/landmarkreader.cpp``
  lays them out for the default pitch, ``LANDMARKS``; the server names them in the left team's
  frame, so a right-side player turns them round, as librcsc does) give its position and head
  direction by a weighted least-squares fit of the seen directions and distances to the known
  places (``localize``: the rotation that best maps the seen offsets onto the flags, the far ones
  weighing less as their quantisation is coarser); its body is the head direction less the head
  angle of ``sense_body``; with fewer than two flags it keeps its last direction (plus the turns
  it sent) and places itself from the one flag, or moves on with its sensed speed;
- **its velocity** and **stamina** from ``sense_body`` (``speed`` is relative to the head);
- **the ball** where it last saw it (``(b)`` or the unnamed close ``(B)``), with the velocity from
  the distance and direction changes, carried on with ``ball_decay`` while unseen; given to the
  team while under ``BALL_VALID`` cycles old;
- **the players** it saw with their uniform numbers, kept ``memory_cycles`` cycles; players seen
  without a number count for the cycle they were seen;
- **the play mode** from the referee's ``hear`` messages (``PlayMode.from_log``; ``goal_l_N`` is
  ``goal_l`` and the score), whose set play it is (``sim.match.TAKER``), the time from the last
  message, and the goalie's holding the ball from ``goalie_catch_ball_X``.

It is much simpler than librcsc's world model (no particle filter, no ball and player tracking
through collisions, no communication, no neck turns: the head stays straight ahead). A message
it cannot read is skipped.

``python -m sim.reference.rcss_team --hfo-dir DIR --team formation --matches 10`` plays a
Touchline team on the left against agent2d's ``base`` team (HFO's 11 ``sample_player``\\s with
their goalie) on the right, one match at a time on rcssserver in synchronous mode (the launch of
``sim.reference.record_match``), and prints each match's score (from its game log) and the goals
for and against and wins, draws and losses.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import select
import shutil
import socket
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sim.actions import ActionType, sanitize
from sim.match import LEFT, RIGHT, TAKER, PlayMode
from sim.match_game import BALL_VALID, Move, PlayerView
from sim.params import ServerParams
from sim.reference.launcher import HFOError, free_port_block
from sim.reference.locate import find_hfo
from sim.reference.rcg import parse_rcg
from sim.reference.record_match import FIRST_PORT, MatchOptions, RcssServer

VERSION = 15
OPPONENT = "base"  #: agent2d's team name here
_PARAMS = ServerParams()


def _landmarks() -> dict[str, tuple[float, float]]:
    """rcssserver's flags and goals on the default pitch (``src/landmarkreader.cpp``: 105 x 68, the
    goal 14.02 wide, the penalty area 16.5 x 40.32, the outer flags 5 m outside the lines), in the
    left team's frame, by the name a ``see`` message gives them (``(f ...)`` and ``(g ...)``)."""
    half_l, half_w, goal, area_x, area_w, out = 52.5, 34.0, 7.01, 36.0, 20.16, 5.0
    table = {
        "g l": (-half_l, 0.0),
        "g r": (half_l, 0.0),
        "f c": (0.0, 0.0),
        "f c t": (0.0, -half_w),
        "f c b": (0.0, half_w),
        "f l t": (-half_l, -half_w),
        "f l b": (-half_l, half_w),
        "f r t": (half_l, -half_w),
        "f r b": (half_l, half_w),
        "f g l t": (-half_l, -goal),
        "f g l b": (-half_l, goal),
        "f g r t": (half_l, -goal),
        "f g r b": (half_l, goal),
        "f p l t": (-area_x, -area_w),
        "f p l c": (-area_x, 0.0),
        "f p l b": (-area_x, area_w),
        "f p r t": (area_x, -area_w),
        "f p r c": (area_x, 0.0),
        "f p r b": (area_x, area_w),
        "f t 0": (0.0, -half_w - out),
        "f b 0": (0.0, half_w + out),
        "f l 0": (-half_l - out, 0.0),
        "f r 0": (half_l + out, 0.0),
    }
    for d in (10, 20, 30, 40, 50):
        table[f"f t l {d}"] = (-d, -half_w - out)
        table[f"f t r {d}"] = (d, -half_w - out)
        table[f"f b l {d}"] = (-d, half_w + out)
        table[f"f b r {d}"] = (d, half_w + out)
    for d in (10, 20, 30):
        table[f"f l t {d}"] = (-half_l - out, -d)
        table[f"f l b {d}"] = (-half_l - out, d)
        table[f"f r t {d}"] = (half_l + out, -d)
        table[f"f r b {d}"] = (half_l + out, d)
    return {name: (float(x), float(y)) for name, (x, y) in table.items()}


LANDMARKS = _landmarks()


# -- messages ---------------------------------------------------------------------------------------
#: one seen object: ``((name) numbers...)``; the name holds no parentheses, numbers none either
_OBJECT = re.compile(r"\(\(([^()]*)\)([^()]*)\)")
_TIME = re.compile(r"\((?:see|sense_body|hear)\s+(-?\d+)")


@dataclass
class Seen:
    """One object of a ``see`` message: its name and numbers as the server sent them."""

    kind: str  #: "f" flag, "g" goal, "b" ball, "p" player, "l" line ("F", "G", "B", "P": close, unnamed)
    name: str  #: the whole name ("f r t", "p \"base\" 3 goalie", ...)
    distance: float | None
    direction: float
    dist_change: float | None = None
    dir_change: float | None = None
    body: float | None = None
    head: float | None = None
    team: str | None = None
    unum: int | None = None
    goalie: bool = False


@dataclass
class See:
    time: int
    objects: list[Seen]


def parse_see(text: str) -> See | None:
    """A ``see`` message's objects, or None when it is not one; an object it cannot read is left out."""
    match = _TIME.match(text)
    if match is None or not text.startswith("(see"):
        return None
    objects = []
    for name, numbers in _OBJECT.findall(text):
        name = name.strip()
        values = []
        for token in numbers.split():
            try:
                values.append(float(token))
            except ValueError:  # the trailing "t" (tackling) or "k" (kicking) of a player
                pass
        if not name or not values:
            continue
        kind = name[0]
        if len(values) == 1:  # a direction only (beyond unum_far_length, or a low quality see)
            seen = Seen(kind, name, None, values[0])
        else:
            seen = Seen(kind, name, values[0], values[1])
            if len(values) >= 4:
                seen.dist_change, seen.dir_change = values[2], values[3]
            if kind in "pP" and len(values) >= 6:
                seen.body, seen.head = values[4], values[5]
        if kind == "p":
            parts = name.split('"')
            if len(parts) >= 3:
                seen.team = parts[1]
                rest = parts[2].split()
                if rest and rest[0].isdigit():
                    seen.unum = int(rest[0])
                seen.goalie = "goalie" in rest
        objects.append(seen)
    return See(int(match.group(1)), objects)


@dataclass
class Body:
    time: int
    view_mode: tuple[str, str] = ("high", "normal")
    stamina: float = 8000.0
    effort: float = 1.0
    speed: float = 0.0
    speed_dir: float = 0.0
    head_angle: float = 0.0


def _group(text: str, key: str) -> list[str] | None:
    match = re.search(r"\(" + key + r"\s+([^()]*)\)", text)
    return match.group(1).split() if match else None


def parse_sense_body(text: str) -> Body | None:
    """A ``sense_body`` message's view mode, stamina, speed and head angle; None when it is not one."""
    match = _TIME.match(text)
    if match is None or not text.startswith("(sense_body"):
        return None
    body = Body(int(match.group(1)))
    try:
        view = _group(text, "view_mode")
        if view and len(view) >= 2:
            body.view_mode = (view[0], view[1])
        stamina = _group(text, "stamina")
        if stamina:
            body.stamina = float(stamina[0])
            if len(stamina) > 1:
                body.effort = float(stamina[1])
        speed = _group(text, "speed")
        if speed:
            body.speed = float(speed[0])
            body.speed_dir = float(speed[1]) if len(speed) > 1 else 0.0
        head = _group(text, "head_angle")
        if head:
            body.head_angle = float(head[0])
    except ValueError:
        return None
    return body


def parse_hear(text: str) -> tuple[int, str, str] | None:
    """A ``hear`` message as ``(time, sender, message)``: the referee's are ``(T, "referee", "play_on")``."""
    match = re.match(r"\(hear\s+(-?\d+)\s+(\S+)\s+(.*)\)\s*$", text.strip("\x00 \n"), re.S)
    if match is None:
        return None
    return int(match.group(1)), match.group(2), match.group(3).strip()


# -- localization -----------------------------------------------------------------------------------
def localize(
    marks: list[tuple[tuple[float, float], float, float]], head: float | None = None
) -> tuple[np.ndarray, float] | None:
    """Where a player stands and which way its head faces (degrees, the frame of the marks) from
    seen landmarks ``((x, y), distance, direction)`` (direction relative to the head, degrees):
    the weighted least-squares rotation and offset that map the seen offsets onto the marks'
    places, each weighing ``1 / distance`` (rcssserver quantises distance on a log scale). With one
    mark it needs the head direction ``head``; None when it cannot tell."""
    if not marks or (len(marks) == 1 and head is None):
        return None
    places = np.array([m[0] for m in marks], dtype=np.float64)
    dist = np.array([m[1] for m in marks], dtype=np.float64)
    angle = np.radians([m[2] for m in marks])
    seen = np.stack([dist * np.cos(angle), dist * np.sin(angle)], axis=1)
    if len(marks) == 1:
        theta = math.radians(head)
    else:
        weight = 1.0 / np.maximum(dist, 1.0)
        weight /= weight.sum()
        place_mean, seen_mean = weight @ places, weight @ seen
        p, s = places - place_mean, seen - seen_mean
        cross = float(weight @ (s[:, 0] * p[:, 1] - s[:, 1] * p[:, 0]))
        dot = float(weight @ (s[:, 0] * p[:, 0] + s[:, 1] * p[:, 1]))
        if abs(cross) + abs(dot) < 1e-9:
            if head is None:
                return None
            theta = math.radians(head)
        else:
            theta = math.atan2(cross, dot)
    c, s_ = math.cos(theta), math.sin(theta)
    rotated = seen @ np.array([[c, s_], [-s_, c]])
    if len(marks) == 1:
        position = places[0] - rotated[0]
    else:
        position = weight @ (places - rotated)
    return position, _norm(math.degrees(theta))


def _norm(angle: float) -> float:
    return (angle + 180.0) % 360.0 - 180.0


def _polar(distance: float, degrees: float) -> np.ndarray:
    r = math.radians(degrees)
    return np.array([distance * math.cos(r), distance * math.sin(r)])


# -- one player's beliefs ---------------------------------------------------------------------------
@dataclass
class Belief:
    """What one player believes (team frame)."""

    unum: int
    goalie: bool
    position: np.ndarray = field(default_factory=lambda: np.zeros(2))
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))
    head: float = 0.0  #: the head's direction
    head_angle: float = 0.0  #: the head relative to the body (sense_body)
    stamina: float = 8000.0
    localized: bool = False
    ball: np.ndarray | None = None
    ball_velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))
    ball_time: int = -(10**6)
    players: dict = field(default_factory=dict)  #: (ours, unum) -> (position, time)
    anonymous: list = field(default_factory=list)  #: (ours or None, position) seen the last see without a number
    anonymous_time: int = -(10**6)
    time: int = 0

    @property
    def body(self) -> float:
        return _norm(self.head - self.head_angle)

    def sense(self, body: Body) -> None:
        self.time = max(self.time, body.time)
        self.stamina = body.stamina
        self.head_angle = body.head_angle
        self.velocity = _polar(body.speed, self.head + body.speed_dir)

    def advance(self) -> None:
        """A new cycle before its see: move on with the sensed velocity."""
        self.position = self.position + self.velocity
        if self.ball is not None:
            self.ball = self.ball + self.ball_velocity
            self.ball_velocity = self.ball_velocity * _PARAMS.ball_decay

    def see(self, seen: See, our_team: str, mirror: bool) -> None:
        self.time = max(self.time, seen.time)
        sign = -1.0 if mirror else 1.0
        marks = []
        for obj in seen.objects:
            if obj.kind in "fg" and obj.distance is not None:
                place = LANDMARKS.get(obj.name)
                if place is not None:
                    marks.append(((sign * place[0], sign * place[1]), obj.distance, obj.direction))
        fix = localize(marks, self.head if self.localized else None)
        if fix is not None:
            self.position, self.head = fix
            self.localized = True
        anonymous = []
        for obj in seen.objects:
            if obj.distance is None:
                continue
            where = self.position + _polar(obj.distance, self.head + obj.direction)
            if obj.kind in "bB":
                velocity = np.zeros(2)
                if obj.dist_change is not None:
                    angle = math.radians(self.head + obj.direction)
                    er = np.array([math.cos(angle), math.sin(angle)])
                    et = np.array([-er[1], er[0]])
                    velocity = self.velocity + obj.dist_change * er + math.radians(obj.dir_change) * obj.distance * et
                elif self.ball is not None and seen.time - self.ball_time <= 2:
                    velocity = self.ball_velocity
                self.ball, self.ball_velocity, self.ball_time = where, velocity, seen.time
            elif obj.kind == "p" and obj.team is not None and obj.unum is not None:
                self.players[(obj.team == our_team, obj.unum)] = (where, seen.time)
            elif obj.kind in "pP":
                ours = None if obj.team is None else obj.team == our_team
                anonymous.append((ours, where))
        self.anonymous, self.anonymous_time = anonymous, seen.time

    def view(
        self, index: int, side: int, mode: PlayMode, ours, score, now: int, holding: bool, kicks_off: bool = False
    ) -> PlayerView:
        age = now - self.ball_time
        ball = ball_velocity = None
        kickable = False
        if self.ball is not None and age < BALL_VALID:
            ball, ball_velocity = self.ball.copy(), self.ball_velocity.copy()
            reach = _PARAMS.player_size + _PARAMS.ball_size + _PARAMS.kickable_margin
            kickable = math.hypot(*(ball - self.position)) <= reach
        mates, mate_ids, rivals, rival_ids = [], [], [], []
        for (mine, unum), (where, seen_at) in self.players.items():
            if now - seen_at >= _PARAMS.memory_cycles or (mine and unum == self.unum):
                continue
            (mates if mine else rivals).append(where)
            (mate_ids if mine else rival_ids).append(unum - 1)
        if now - self.anonymous_time <= 1:
            known = mates + rivals
            for mine, where in self.anonymous:
                if any(math.hypot(*(where - other)) < 2.0 for other in known):
                    continue
                if mine is True:
                    mates.append(where)
                    mate_ids.append(-1)
                elif mine is False:
                    rivals.append(where)
                    rival_ids.append(-1)
        return PlayerView(
            index=index,
            goalie=self.goalie,
            side=side,
            mode=mode,
            ours=ours,
            time=now,
            score=score,
            position=self.position.copy(),
            velocity=self.velocity.copy(),
            body=self.body,
            stamina=self.stamina,
            ball=ball,
            ball_velocity=ball_velocity,
            ball_age=max(age, 0),
            kickable=kickable,
            teammates=np.array(mates, dtype=np.float64).reshape(-1, 2),
            teammate_ids=np.array(mate_ids, dtype=np.int64),
            opponents=np.array(rivals, dtype=np.float64).reshape(-1, 2),
            opponent_ids=np.array(rival_ids, dtype=np.int64),
            holding=holding,
            kicks_off=kicks_off,
        )


def command_text(command) -> str | None:
    """A Touchline command as rcssserver's player command; None for NOOP (nothing is sent)."""
    if isinstance(command, Move):
        x, y = float(command.x), float(command.y)
        if not (math.isfinite(x) and math.isfinite(y)):
            return None
        return f"(move {x:.4f} {y:.4f})"
    action, _ = sanitize(command)
    kind, power, direction = action.type, float(action.power), float(action.direction)
    if kind == ActionType.DASH:
        return f"(dash {power:.4f} {direction:.4f})"
    if kind == ActionType.TURN:
        return f"(turn {direction:.4f})"
    if kind == ActionType.KICK:
        return f"(kick {power:.4f} {direction:.4f})"
    if kind == ActionType.TACKLE:
        return f"(tackle {direction:.4f})"
    if kind == ActionType.CATCH:
        return f"(catch {direction:.4f})"
    return None


# -- the team on the server -------------------------------------------------------------------------
class RcssTeam:
    """A Touchline ``Team`` playing one side on rcssserver (the module's doc)."""

    def __init__(self, team, name: str = "touchline", host: str = "127.0.0.1", port: int = 6000, players: int = 11):
        self.team, self.name, self.host, self.port, self.count = team, name, host, port, players
        self.sockets: list[socket.socket] = []
        self.addresses: list[tuple[str, int]] = []
        self.beliefs: list[Belief] = []
        self.side = LEFT
        self.mode = PlayMode.BEFORE_KICK_OFF
        self.kick_off_side = LEFT  #: who takes the next kick-off (rcssserver's first is the left's)
        self.score = [0, 0]  #: left, right
        self.time = 0
        self.holding = False
        self.cycles = 0  #: the cycles the team acted in
        self.sent = 0  #: commands sent
        self.skipped = 0  #: messages that could not be read
        self.error: BaseException | None = None
        self._stop = threading.Event()

    # connection
    def connect(self, seed: int = 0, timeout: float = 30.0) -> None:
        for k in range(self.count):
            sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            sock.bind(("", 0))
            sock.settimeout(timeout)
            goalie = " (goalie)" if k == 0 else ""
            sock.sendto(f"(init {self.name} (version {VERSION}){goalie})\0".encode(), (self.host, self.port))
            while True:
                try:
                    data, address = sock.recvfrom(65536)
                except TimeoutError:
                    raise HFOError(f"rcssserver did not answer player {k + 1}'s init within {timeout:.0f} s") from None
                text = data.decode(errors="replace").strip("\x00 \n")
                if text.startswith("(error"):
                    raise HFOError(f"rcssserver refused player {k + 1}: {text}")
                init = re.match(r"\(init\s+([lr])\s+(\d+)\s+(\S+?)\)", text)
                if init:
                    break
            side, unum, mode = init.groups()
            if k == 0:
                self.side = LEFT if side == "l" else RIGHT
            self._set_mode(mode)
            self.sockets.append(sock)
            self.addresses.append(address)
            self.beliefs.append(Belief(int(unum), k == 0))
            sock.setblocking(False)
        self.team.reset(self.side, self.count, seed)

    def _set_mode(self, message: str) -> None:
        goal = re.fullmatch(r"goal_([lr])_(\d+)", message)
        if goal:
            self.score[0 if goal.group(1) == "l" else 1] = int(goal.group(2))
            message = f"goal_{goal.group(1)}"
            self.kick_off_side = RIGHT if goal.group(1) == "l" else LEFT  # the side that conceded
        if message == "half_time":  # TimeRef: the second half's kick-off is the right team's
            self.kick_off_side = RIGHT
        elif message == "time_extended":  # extra halves alternate
            self.kick_off_side = -self.kick_off_side
        if message in ("kick_off_l", "kick_off_r"):
            self.kick_off_side = LEFT if message.endswith("l") else RIGHT
        catch = re.fullmatch(r"goalie_catch_ball_([lr])", message)
        if catch:
            self.holding = (catch.group(1) == "l") == (self.side == LEFT)
            return
        try:
            mode = PlayMode.from_log(message)
        except ValueError:
            return  # the referee's other calls: half_time, time_up, cards, ...
        if mode != self.mode and mode != PlayMode.FREE_KICK_L and mode != PlayMode.FREE_KICK_R:
            self.holding = False
        if mode == PlayMode.PLAY_ON:
            self.holding = False
        self.mode = mode

    def handle(self, k: int, text: str) -> bool:
        """One message to player ``k``; True when it is the server's ``(think)``."""
        text = text.strip("\x00 \n")
        try:
            if text.startswith("(think"):
                return True
            belief = self.beliefs[k]
            if text.startswith("(sense_body"):
                body = parse_sense_body(text)
                if body is None:
                    self.skipped += 1
                    return False
                if body.time > belief.time:
                    belief.advance()
                belief.sense(body)
                self.time = max(self.time, body.time)
            elif text.startswith("(see"):
                seen = parse_see(text)
                if seen is None:
                    self.skipped += 1
                    return False
                belief.see(seen, self.name, self.side == RIGHT)
            elif text.startswith("(hear"):
                heard = parse_hear(text)
                if heard is not None and heard[1] == "referee" and k == 0:
                    self._set_mode(heard[2])
                    self.time = max(self.time, heard[0])
        except (ValueError, IndexError, TypeError, ZeroDivisionError, np.linalg.LinAlgError):
            self.skipped += 1
        return False

    def views(self) -> list[PlayerView]:
        taker = TAKER.get(self.mode)
        ours = None if taker is None else taker == self.side
        score = (self.score[0], self.score[1]) if self.side == LEFT else (self.score[1], self.score[0])
        return [
            belief.view(
                k,
                self.side,
                self.mode,
                ours,
                score,
                self.time,
                self.holding and belief.goalie,
                self.kick_off_side == self.side,
            )
            for k, belief in enumerate(self.beliefs)
        ]

    def act(self, ready: list[int]) -> None:
        views = self.views()
        try:
            commands = list(self.team.act(views))
        except Exception:  # a broken team sends nothing this cycle
            commands = []
        for k in ready:
            text = command_text(commands[k]) if k < len(commands) else None
            belief = self.beliefs[k]
            if text is not None:
                self._send(k, text)
                self.sent += 1
                if text.startswith("(move") and self.mode in _MOVE_MODES:
                    command = commands[k]
                    belief.position = np.array([float(command.x), float(command.y)])
                elif text.startswith("(turn"):
                    moment = float(text[6:-1])
                    speed = math.hypot(*belief.velocity)
                    belief.head = _norm(belief.head + moment / (1.0 + _PARAMS.inertia_moment * speed))
            self._send(k, "(done)")
        self.cycles += 1

    def _send(self, k: int, text: str) -> None:
        try:
            self.sockets[k].sendto((text + "\0").encode(), self.addresses[k])
        except OSError:
            pass

    def run(self, idle_limit: float = 60.0) -> None:
        """Answer the server until it stops (no message for ``idle_limit`` seconds) or ``stop()``."""
        thinking = [False] * self.count
        first_think = None
        last_message = time.monotonic()
        by_fd = {sock.fileno(): k for k, sock in enumerate(self.sockets)}
        while not self._stop.is_set():
            readable, _, _ = select.select(self.sockets, [], [], 0.05)
            now = time.monotonic()
            for sock in readable:
                k = by_fd[sock.fileno()]
                while True:
                    try:
                        data = sock.recv(65536)
                    except (BlockingIOError, InterruptedError):
                        break
                    except OSError:
                        break
                    last_message = now
                    if self.handle(k, data.decode(errors="replace")):
                        thinking[k] = True
                        first_think = first_think or now
            if first_think is not None and (all(thinking) or now - first_think > 0.5):
                self.act([k for k in range(self.count) if thinking[k]])
                thinking = [False] * self.count
                first_think = None
            if now - last_message > idle_limit:
                return

    def stop(self) -> None:
        self._stop.set()

    def close(self) -> None:
        for sock in self.sockets:
            sock.close()
        self.sockets = []


_MOVE_MODES = {PlayMode.BEFORE_KICK_OFF, PlayMode.AFTER_GOAL_L, PlayMode.AFTER_GOAL_R}


# -- a match against agent2d ------------------------------------------------------------------------
@dataclass
class Result:
    number: int
    score: tuple[int, int]  #: (touchline, base)
    wall_s: float
    cycles: int  #: the cycles the team acted in
    sent: int  #: commands the team sent
    moved: float  #: the greatest distance a Touchline field player got from its kick-off place (from the log)
    seed: int

    def as_dict(self) -> dict:
        return {
            "match": self.number,
            "for": self.score[0],
            "against": self.score[1],
            "wall_s": round(self.wall_s, 1),
            "cycles": self.cycles,
            "sent": self.sent,
            "moved_m": round(self.moved, 1),
            "seed": self.seed,
        }


def play_against_base(
    hfo_dir: str | os.PathLike | None,
    team,
    options: MatchOptions,
    *,
    number: int = 1,
    nice: int = 10,
    port: int | None = None,
    keep: Path | None = None,
) -> Result:
    """One match: ``team`` (a Touchline ``Team``) on the left, agent2d's base team on the right."""
    root = find_hfo(hfo_dir)
    if port is None:
        port = free_port_block(FIRST_PORT)
    timeout = 120.0 + 0.2 * options.cycles * (1 + options.extra_halves)
    client = RcssTeam(team, port=port)
    thread = None
    start = time.monotonic()
    with RcssServer(root, options, port, nice=nice) as server:
        try:
            client.connect(seed=options.seed)
            thread = threading.Thread(target=client.run, name="rcss-team", daemon=True)
            thread.start()
            for unum in range(1, 12):
                server.add_agent2d(OPPONENT, unum)
            server.wait_over(timeout)
            wall = time.monotonic() - start
        finally:  # the client goes before the server's processes are stopped
            client.stop()
            if thread is not None:
                thread.join(timeout=5.0)
            client.close()
        logs = server.log_dir
        if keep is not None:
            keep.mkdir(parents=True, exist_ok=True)
            shutil.copy(logs / "match.rcg", keep / f"match_{number}.rcg")
            shutil.copy(logs / "match.rcl", keep / f"match_{number}.rcl")
        log = parse_rcg(logs / "match.rcg")
    _, left, right, goals_l, goals_r = log.teams[-1]
    if (left, right) != (client.name, OPPONENT):
        raise HFOError(f"the game log has teams {left} and {right}, not {client.name} and {OPPONENT}")
    moved = 0.0
    for unum in range(2, 12):
        track = log.players.get(f"l{unum}")
        if track is not None and len(track.position):
            moved = max(moved, float(np.max(np.hypot(*(track.position - track.position[0]).T))))
    return Result(number, (goals_l, goals_r), wall, client.cycles, client.sent, moved, options.seed)


def tally(results: list[Result]) -> dict:
    goals_for = sum(r.score[0] for r in results)
    against = sum(r.score[1] for r in results)
    won = sum(r.score[0] > r.score[1] for r in results)
    drawn = sum(r.score[0] == r.score[1] for r in results)
    return {
        "matches": len(results),
        "for": goals_for,
        "against": against,
        "won": won,
        "drawn": drawn,
        "lost": len(results) - won - drawn,
    }


def main(argv: list[str] | None = None) -> None:
    from teachers.teams import TEAMS, make_team  # teachers builds on sim: only the command needs it

    parser = argparse.ArgumentParser(prog="python -m sim.reference.rcss_team", description=__doc__.split("\n")[0])
    parser.add_argument("--hfo-dir", help="a built HFO (default: $TOUCHLINE_HFO_DIR)")
    parser.add_argument("--team", default="formation", choices=sorted(TEAMS))
    parser.add_argument("--matches", type=int, default=10)
    parser.add_argument("--half-time", type=int, default=3000, help="cycles per half (a multiple of 10)")
    parser.add_argument("--seed", type=int, default=1, help="rcssserver's random_seed of the first match (+1 each)")
    parser.add_argument("--nice", type=int, default=10, help="niceness of rcssserver and agent2d (0: none)")
    parser.add_argument("--keep-logs", help="folder to keep each match's .rcg and .rcl in")
    parser.add_argument("--json", action="store_true", help="print the results as one JSON object at the end")
    args = parser.parse_args(argv)
    if args.matches < 1:
        parser.error("--matches must be at least 1")
    try:
        base = MatchOptions(half_time=args.half_time, seed=args.seed)
    except ValueError as error:
        parser.error(str(error))
    results = []
    for k in range(args.matches):
        options = MatchOptions(half_time=base.half_time, seed=base.seed + k)
        keep = Path(args.keep_logs) if args.keep_logs else None
        result = play_against_base(args.hfo_dir, make_team(args.team), options, number=k + 1, nice=args.nice, keep=keep)
        results.append(result)
        if not args.json:
            print(
                f"match {k + 1}: {args.team} {result.score[0]} - {result.score[1]} {OPPONENT} "
                f"({result.wall_s:.1f} s, seed {options.seed})",
                flush=True,
            )
    total = tally(results)
    if args.json:
        out = {"team": args.team, "opponent": "agent2d base", "half_time": args.half_time, **total}
        out["results"] = [r.as_dict() for r in results]
        print(json.dumps(out))
    else:
        print(
            f"{args.team} v agent2d base, {total['matches']} matches of 2 x {args.half_time} cycles: "
            f"goals for {total['for']}, against {total['against']}, "
            f"won {total['won']}, drawn {total['drawn']}, lost {total['lost']}"
        )


if __name__ == "__main__":
    main(sys.argv[1:])
