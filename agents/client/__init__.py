"""Connect any policy to a Touchline match server over zenoh (docs/PROTOCOL.md).

    from agents.client import Client
    import teachers

    with Client(connect=["tcp/127.0.0.1:7450"], team="offense") as client:
        client.join()                       # waits for the server if it is not up yet
        trials = client.play(teachers.make("teacher"))

The modules, one job each:

- ``network``: ``Client`` (join a seat, receive observations, send actions, ``play`` a policy),
  ``Seat`` (what the join granted), ``Message``, ``JoinError``;
- ``team``: ``Team``, several seats of one team played from one process over one zenoh session,
  by default in one bundle (one observation and one action message a cycle for the team);
- ``full_match``: ``MatchTeamClient``, one team of a served full match (``sim.server.MatchSession``):
  every seat of its side in one bundle, the team's ``act(views)`` called once a cycle on the
  ``PlayerView``s rebuilt from the messages;
- ``arena_mirror``: ``ArenaMirror``, the served arena copied on the agent's side for policies that
  read its state rather than its frames (the navigation teachers), and ``MirrorDiverged``;
- ``hfo_facade``: ``HFOEnvironment``, HFO's Python agent API (``connectToServer``, ``getState``,
  ``act``, ``step``) with HFO's action numbers and statuses, for porting HFO agents.

The arena teachers are registered by name with the other teachers (``teachers.ARENA_TEACHERS``);
``agents.policies.resolve_policy(name, arena=mirror.env)`` builds one on a mirror.

Every public name is importable from ``agents.client``.
"""

from agents.client.arena_mirror import ArenaMirror, MirrorDiverged
from agents.client.full_match import MatchTeamClient
from agents.client.hfo_facade import (
    CAPTURED_BY_DEFENSE,
    CATCH,
    DASH,
    DEFEND_GOAL,
    DRIBBLE,
    DRIBBLE_TO,
    GO_TO_BALL,
    GOAL,
    HFO_NOOP,
    IN_GAME,
    INTERCEPT,
    KICK,
    KICK_TO,
    MARK_PLAYER,
    MOVE,
    MOVE_TO,
    OUT_OF_BOUNDS,
    OUT_OF_TIME,
    PASS,
    REDUCE_ANGLE_TO_GOAL,
    REORIENT,
    SERVER_DOWN,
    SHOOT,
    STATUS_NAMES,
    TACKLE,
    TURN,
    HFOEnvironment,
)
from agents.client.network import Client, JoinError, Message, Seat, action_set_for
from agents.client.team import Team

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
    "ArenaMirror",
    "Client",
    "HFOEnvironment",
    "JoinError",
    "MatchTeamClient",
    "Message",
    "MirrorDiverged",
    "Seat",
    "Team",
    "action_set_for",
]
