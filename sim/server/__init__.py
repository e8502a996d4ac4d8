"""The match server: HFO trials or navigation arena rounds whose seats are local policies or network
agents over Eclipse Zenoh.

A ``MatchServer`` runs a ``Session``: ``HFOSession`` steps an ``HFOGame`` exactly as
``sim.hfo.run_trials`` does (trial ``i`` seeded ``trial_seed(config.seed, i)``, every policy reset
with ``seed = trial_seed + seat_index``), so a session whose remote agents run the same policies
gives the same outcomes and trajectories as an in-process run; ``ArenaSession`` plays a navigation
env (grid or room task) with one seat, round ``i`` reset with ``seed = trial_seed(config.seed, i)``.
Both share one join handshake, liveliness, deadline and error path. The wire protocol (keys, JSON
messages, frames as bytes, the join handshake, errors, deadlines) is documented in docs/PROTOCOL.md;
this docstring documents the Python API. The modules:

- ``protocol``: the protocol version, keys, message fields and limits, signing, ``BadMessage`` and its codes;
- ``session``: the ``Session`` interface a kind of session implements, and ``SeatInfo``;
- ``hfo_session``, ``arena_session``, ``match_session``: the three kinds (``HFOSession``,
  ``ArenaSession``, ``MatchSession``: full matches, m v n, teams joined as bundles);
- ``action_sets``: the action sets an HFO seat may play over the network (HFO's low-, high- and
  mid-level sets, ``ACTION_SETS``), how the join reply describes each and how an action is checked;
- ``options``: ``ServeOptions`` (the ``[serve]`` table) and ``zenoh_config``;
- ``seats``: ``SeatTable``, the seats and who holds them (reservations, seat keys, liveliness);
- ``server``: ``MatchServer``, the cycle loop, input checking and error replies.

Python API (for the league and for tests)::

    from sim.hfo import HFOConfig
    from sim.server import ArenaConfig, ArenaSession, MatchServer, ServeOptions
    import teachers

    config = HFOConfig(offense=1, defense=1, trials=20, seed=7)
    seats = [None, teachers.make("goalie")]       # None: a remote seat, a policy: a local seat
    options = ServeOptions(server="lab", match="m1", listen=("tcp/127.0.0.1:7450",))
    with MatchServer(config, seats, options=options, record_trajectories=True,
                     sink=lambda cycle: None, on_trial=print) as server:
        server.wait_for_seats(timeout=60)        # optional: run() waits for them too
        records = server.run()                   # list[TrialRecord], as run_trials returns

    arena = ArenaSession(ArenaConfig(task="Grid", size=5, rounds=3, seed=1))
    with MatchServer(arena, [None], options=options) as server:
        records = server.run()                   # list[ArenaRecord]

    from teachers.teams import make_team
    match = MatchSession(MatchConfig(half_time=300, seed=3))       # 22 seats: left 0..10, right 11..21
    local = match.team_policies(1, make_team("formation"))         # the left team played in-process
    fallback = dict(enumerate(match.team_policies(-1, make_team("formation")), start=11))
    with MatchServer(match, [*local, *[None] * 11], options=options, fallback=fallback) as server:
        records = server.run()                   # list[MatchSessionRecord]

- ``config``: an ``HFOConfig`` (an HFO session is built from it, with ``params``) or a ``Session``.
- ``seats``: one entry per seat (HFO: per player, offense first then defense, the first defender
  is the goalie; arenas: one); ``None`` marks a remote seat, anything with ``act``/``reset`` is a
  local policy called in-process.
- ``fallback``: ``{seat_index: policy}`` for remote seats whose agent is gone (default: the
  session's idle action: NOOP in HFO; in an arena the round waits for the agent).
- ``sink(cycle_record)``: called after every cycle with the session's record of it. HFO: a dict
  ``{"trial", "cycle", "status", "events", "actions" (n, 3) array, "late" (seat indices), "ball",
  "ball_velocity", "players", "player_velocities", "body_angles", "stamina"}`` (arrays are copies:
  keep them); the live Rerun streamer plugs in here. Arenas: ``{"trial", "cycle", "status", "late",
  "actions", "reward", "info"}`` (rooms add ``position`` and ``heading``). The same record goes to
  the monitor key when someone subscribes to it.
- ``on_trial(record)`` and ``on_event(event_dict)``: called as trials end and agents come and go.
- ``run(trials=None)`` plays the session's trials (or ``trials``) from ``first_trial`` and returns
  their records (``keep_records=False`` keeps none: for endless sessions). ``stop(reason)`` may be
  called from any thread or a signal handler: the current trial is abandoned, agents are told.
- ``status()`` returns seats, connection state, per-seat error counts and the current cycle.

Threads: zenoh delivers actions on its own threads; they are validated there (unsigned or forged
input is counted only, signed bad input is answered on the seat's error key, and neither reaches the
game) and the main thread is woken once a cycle when
every connected remote seat has acted. Nothing is queried per cycle; publishers are declared once.
"""

from sim.server.action_sets import ACTION_SETS
from sim.server.arena_session import ArenaConfig, ArenaRecord, ArenaSession, make_arena_env
from sim.server.hfo_session import ACTION_NAMES, OBSERVATION_ENCODINGS, HFOSession, parse_action
from sim.server.match_session import MatchConfig, MatchSession, MatchSessionRecord
from sim.server.options import MODES, ServeOptions, zenoh_config
from sim.server.protocol import (
    DEFAULT_ENDPOINT,
    JOIN_GRACE_S,
    KEY_ROOT,
    PLAYING,
    PROTOCOL_VERSION,
    BadMessage,
    Keys,
    decode_json,
)
from sim.server.seats import SeatTable
from sim.server.server import MatchServer, serve
from sim.server.session import SeatInfo, Session

__all__ = [
    "ACTION_NAMES",
    "ACTION_SETS",
    "DEFAULT_ENDPOINT",
    "JOIN_GRACE_S",
    "KEY_ROOT",
    "MODES",
    "OBSERVATION_ENCODINGS",
    "PLAYING",
    "PROTOCOL_VERSION",
    "ArenaConfig",
    "ArenaRecord",
    "ArenaSession",
    "BadMessage",
    "HFOSession",
    "Keys",
    "MatchConfig",
    "MatchServer",
    "MatchSession",
    "MatchSessionRecord",
    "SeatInfo",
    "SeatTable",
    "ServeOptions",
    "Session",
    "decode_json",
    "make_arena_env",
    "parse_action",
    "serve",
    "zenoh_config",
]
