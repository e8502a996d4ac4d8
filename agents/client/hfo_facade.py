"""``HFOEnvironment``: a facade with HFO's Python agent API (``connectToServer``, ``getState``,
``act``, ``step``) over a Touchline server, for porting HFO agents; it speaks HFO's action numbers
(``sim.actions.HFO_ACTION_IDS`` for the low-level commands, ``sim.highlevel.HighLevelType`` and
``MidLevelType`` for the others) and statuses. ``action_set`` picks the set the seat joins with:
``"low"`` (DASH, TURN, TACKLE, KICK, CATCH, NOOP), ``"high"`` (MOVE, SHOOT, PASS, DRIBBLE and the
defense's behaviours, which the server plays from the seat's view) or ``"mid"`` (KICK_TO, MOVE_TO,
DRIBBLE_TO, INTERCEPT). PASS and MARK_PLAYER take HFO's uniform number, as HFO's API does and as
the feature vectors give it (``unum / 100``)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from agents.client.network import Client, Message
from sim import features as F
from sim.actions import FROM_HFO_ACTION_IDS, HFO_ACTION_IDS, NOOP, Action, ActionType
from sim.hfo import Outcome
from sim.highlevel import (
    HIGH_NOOP,
    MID_LEVEL_PARAMETERS,
    HighLevelAction,
    HighLevelType,
    MidLevelAction,
    MidLevelType,
    as_high_level,
)
from sim.server import DEFAULT_ENDPOINT

#: HFO's status for a server that went away (HFO's other statuses equal ``sim.hfo.Outcome``).
SERVER_DOWN = 5
STATUS_NAMES = {**{outcome.name: int(outcome) for outcome in Outcome}, "SERVER_DOWN": SERVER_DOWN}


class HFOEnvironment:
    """HFO's Python agent API over a Touchline server, for porting HFO agents::

        env = HFOEnvironment(connect=["tcp/127.0.0.1:7450"])
        env.connectToServer(team_name="base_left")
        for episode in range(10):
            status = IN_GAME
            while status == IN_GAME:
                state = env.getState()
                env.act(DASH, 20.0, 0.0)      # HFO's action numbers: CATCH 12, NOOP 13
                status = env.step()

    ``step`` returns HFO's statuses: IN_GAME 0, GOAL 1, CAPTURED_BY_DEFENSE 2, OUT_OF_BOUNDS 3,
    OUT_OF_TIME 4, SERVER_DOWN 5. With ``action_set="high"``, ``env.act(SHOOT)``,
    ``env.act(PASS, 11)`` (HFO's uniform number) and the rest of HFO's high-level actions; an
    action the seat cannot take plays NOOP and ``last_error`` says why."""

    def __init__(
        self,
        connect: Sequence[str] = (DEFAULT_ENDPOINT,),
        *,
        server: str = "touchline",
        match: str = "match",
        wait_s: float = 60.0,
        action_set: str = "low",
    ):
        if action_set not in ("low", "high", "mid"):
            raise ValueError(f"action_set must be 'low', 'high' or 'mid', got {action_set!r}")
        self._options = {"connect": connect, "server": server, "match": match, "wait_s": wait_s}
        self.action_set = action_set
        self.client: Client | None = None
        self._message: Message | None = None
        self._action = NOOP
        self._between_trials = True
        self.last_error: str | None = None  #: why the last ``act`` played NOOP instead, if it did
        self._from_hfo_unum: dict[int, int] = {}  #: HFO uniform number -> Touchline's, of the other players

    def connectToServer(
        self,
        team_name: str = "base_left",
        play_goalie: bool = False,  # noqa: N802 - HFO's name
        unum: int | None = None,
        rejoin: dict | None = None,
    ) -> None:
        team = {"base_left": "offense", "base_right": "defense"}.get(team_name, team_name)
        self.client = Client(
            **self._options,
            team=team,
            role="goalie" if play_goalie else None,
            unum=unum,
            rejoin=rejoin,
            name="hfo-facade",
            action_set=self.action_set,
        )
        spec = self.client.join().spec
        # HFO numbers a team's players in its own order (sim.features.hfo_unums); PASS names a
        # teammate, MARK_PLAYER an opponent, each by HFO's number
        offense, defense = (
            (spec.teammates + 1, spec.opponents) if spec.team == "offense" else (spec.opponents, spec.teammates + 1)
        )
        numbers = F.hfo_unums(offense, defense)
        mates, others = numbers if spec.team == "offense" else numbers[::-1]
        named = mates if spec.team == "offense" else others
        self._from_hfo_unum = {
            hfo: unum for unum, hfo in enumerate(named, start=1) if spec.team == "defense" or unum != spec.unum
        }

    def _next(self) -> None:
        self._message = self.client.receive()
        self._action = NOOP

    def getState(self) -> np.ndarray:  # noqa: N802
        """The current observation (after a trial ended: the next trial's first)."""
        if self._message is None or self._between_trials:
            self._next()
            self._between_trials = False
        if self._message.kind == "end":
            return np.zeros(self.client.seat.spec.observation_size)
        return self._message.observation

    def act(self, action_type: int, *params: float) -> None:
        """Queue this cycle's action, with HFO's action numbers and parameters: in the low-level set
        DASH 0 (power, direction), TURN 1 (direction), TACKLE 2 (direction), KICK 3 (power,
        direction), CATCH 12, NOOP 13; in the mid-level set KICK_TO 4 (x, y, speed), MOVE_TO 5 and
        DRIBBLE_TO 6 (x, y), INTERCEPT 7; in the high-level set MOVE 8, SHOOT 9, PASS 10 (HFO's
        uniform number), DRIBBLE 11, CATCH 12, NOOP 13, REDUCE_ANGLE_TO_GOAL 15, MARK_PLAYER 16
        (HFO's uniform number), DEFEND_GOAL 17, GO_TO_BALL 18, REORIENT 19."""
        self.last_error = None
        try:
            self._action = self._queued(int(action_type), [float(p) for p in params])
        except (TypeError, ValueError, OverflowError) as error:
            self._action = HIGH_NOOP if self.action_set == "high" else NOOP
            self.last_error = str(error)

    def _queued(self, number: int, params: list[float]):
        if number == HighLevelType.NOOP:
            return HIGH_NOOP if self.action_set == "high" else NOOP
        if self.action_set == "high":
            kind = HighLevelType(number)
            if kind in (HighLevelType.PASS, HighLevelType.MARK_PLAYER):
                if not params or int(params[0]) not in self._from_hfo_unum:
                    raise ValueError(
                        f"{kind.name} takes HFO's uniform number of one of {sorted(self._from_hfo_unum)}, got {params}"
                    )
                return as_high_level(HighLevelAction(kind, self._from_hfo_unum[int(params[0])]), self.client.seat.spec)
            return as_high_level(HighLevelAction(kind), self.client.seat.spec)  # the other team's: ValueError
        if self.action_set == "mid":
            kind = MidLevelType(number)
            given = dict(zip(MID_LEVEL_PARAMETERS[kind], params, strict=False))
            return MidLevelAction(kind, given.get("x", 0.0), given.get("y", 0.0), given.get("speed", 0.0))
        kind = FROM_HFO_ACTION_IDS.get(number)
        if kind is None:
            raise ValueError(f"{number} is not one of HFO's low-level actions {sorted(FROM_HFO_ACTION_IDS)}")
        if kind.name in ("TURN", "TACKLE", "CATCH"):
            return Action(kind, 0.0, params[0] if params else 0.0)
        return Action(kind, *(params + [0.0, 0.0])[:2])

    def step(self) -> int:
        """Send the queued command and wait for the next cycle; returns the trial status."""
        if self._message is None or self._between_trials:
            self.getState()
        if self._message.kind == "end":
            return SERVER_DOWN
        self.client.send(self._message.trial, self._message.cycle, self._action)
        self._next()
        if self._message.kind == "end":
            return SERVER_DOWN
        if self._message.status != "IN_GAME":
            self._between_trials = True
        return STATUS_NAMES[self._message.status]

    def getUnum(self) -> int:  # noqa: N802
        return self.client.seat.unum

    def getNumTeammates(self) -> int:  # noqa: N802
        return self.client.seat.spec.teammates

    def getNumOpponents(self) -> int:  # noqa: N802
        return self.client.seat.spec.opponents

    @staticmethod
    def statusToString(status: int) -> str:  # noqa: N802
        return {value: name for name, value in STATUS_NAMES.items()}.get(status, f"unknown status {status}")

    def close(self) -> None:
        if self.client is not None:
            self.client.close()


#: HFO's constants, for ported agents (``from agents.client import DASH, IN_GAME, ...``); the action
#: numbers are ``sim.actions.HFO_ACTION_IDS``'s
IN_GAME, GOAL, CAPTURED_BY_DEFENSE, OUT_OF_BOUNDS, OUT_OF_TIME = (int(o) for o in Outcome)
DASH, TURN, TACKLE, KICK, CATCH, HFO_NOOP = (HFO_ACTION_IDS[kind] for kind in ActionType)
KICK_TO, MOVE_TO, DRIBBLE_TO, INTERCEPT = (int(kind) for kind in MidLevelType)
MOVE, SHOOT, PASS, DRIBBLE = (int(HighLevelType[name]) for name in ("MOVE", "SHOOT", "PASS", "DRIBBLE"))
REDUCE_ANGLE_TO_GOAL, MARK_PLAYER, DEFEND_GOAL, GO_TO_BALL, REORIENT = (
    int(HighLevelType[name])
    for name in ("REDUCE_ANGLE_TO_GOAL", "MARK_PLAYER", "DEFEND_GOAL", "GO_TO_BALL", "REORIENT")
)


__all__ = [
    "CAPTURED_BY_DEFENSE",
    "CATCH",
    "DASH",
    "DEFEND_GOAL",
    "DRIBBLE",
    "DRIBBLE_TO",
    "GOAL",
    "GO_TO_BALL",
    "HFO_NOOP",
    "INTERCEPT",
    "IN_GAME",
    "KICK",
    "KICK_TO",
    "MARK_PLAYER",
    "MOVE",
    "MOVE_TO",
    "OUT_OF_BOUNDS",
    "OUT_OF_TIME",
    "PASS",
    "REDUCE_ANGLE_TO_GOAL",
    "REORIENT",
    "SERVER_DOWN",
    "SHOOT",
    "STATUS_NAMES",
    "TACKLE",
    "TURN",
    "HFOEnvironment",
]
