"""``HFOEnvironment``: a facade with HFO's Python agent API (``connectToServer``, ``getState``,
``act``, ``step``) over a Touchline server, for porting HFO agents; it speaks HFO's action numbers
(``sim.actions.HFO_ACTION_IDS``) and statuses."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from agents.client.network import Client, Message
from sim.actions import FROM_HFO_ACTION_IDS, HFO_ACTION_IDS, NOOP, Action, ActionType
from sim.hfo import Outcome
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
    OUT_OF_TIME 4, SERVER_DOWN 5."""

    def __init__(
        self,
        connect: Sequence[str] = (DEFAULT_ENDPOINT,),
        *,
        server: str = "touchline",
        match: str = "match",
        wait_s: float = 60.0,
    ):
        self._options = {"connect": connect, "server": server, "match": match, "wait_s": wait_s}
        self.client: Client | None = None
        self._message: Message | None = None
        self._action: Action = NOOP
        self._between_trials = True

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
        )
        self.client.join()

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
        """Queue this cycle's command, with HFO's action numbers (DASH 0, TURN 1, TACKLE 2, KICK 3,
        CATCH 12, NOOP 13) and HFO's parameters (DASH power, direction; TURN direction; ...)."""
        kind = FROM_HFO_ACTION_IDS.get(int(action_type))
        if kind is None:
            self._action = NOOP
            return
        if kind.name in ("TURN", "TACKLE", "CATCH"):
            self._action = Action(kind, 0.0, params[0] if params else 0.0)
        else:
            self._action = Action(kind, *(list(params) + [0.0, 0.0])[:2])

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


__all__ = [
    "CAPTURED_BY_DEFENSE",
    "CATCH",
    "DASH",
    "GOAL",
    "HFO_NOOP",
    "IN_GAME",
    "KICK",
    "OUT_OF_BOUNDS",
    "OUT_OF_TIME",
    "SERVER_DOWN",
    "STATUS_NAMES",
    "TACKLE",
    "TURN",
    "HFOEnvironment",
]
