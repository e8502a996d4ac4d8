"""``touchline play``: connect a policy to a running server as a network agent (an HFO seat or an
arena seat; the arena teachers (``teachers.ARENA_TEACHERS``) play on an ``agents.client.ArenaMirror``
of the served arena)."""

from __future__ import annotations

import argparse
import gc
import json
import os
import signal
import sys
from pathlib import Path

from agents.client import ArenaMirror, Client, JoinError, MirrorDiverged
from agents.policies import SPEC_HELP, resolve_policy, seat_kind
from sim.server import DEFAULT_ENDPOINT


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--policy",
        required=True,
        help=f"the policy: {SPEC_HELP}",
    )
    parser.add_argument(
        "--connect",
        action="append",
        metavar="ENDPOINT",
        help=f"the server's (or a router's) zenoh endpoint (default {DEFAULT_ENDPOINT})",
    )
    parser.add_argument(
        "--team",
        choices=("offense", "defense", "base_left", "base_right"),
        help="the team to play for (base_left/base_right: HFO's names)",
    )
    parser.add_argument("--role", choices=("player", "goalie", "any"), help="ask for the goalie or a field player")
    parser.add_argument("--unum", type=int, help="preferred uniform number")
    parser.add_argument("--server", default="touchline", help="server name in the keys")
    parser.add_argument("--match", default="match", help="match name in the keys")
    parser.add_argument("--name", help="the agent's name in the server's logs (default: the policy name)")
    parser.add_argument(
        "--token-file",
        metavar="FILE",
        help="keep the seat's key here (mode 0600); if the file exists, rejoin the seat it names (after a "
        "crash). A key the server refuses (a restarted server) is dropped and the agent joins afresh",
    )
    parser.add_argument(
        "--zenoh-config", metavar="FILE", help="zenoh JSON5 config to start from (TLS, user/password; docs/DEPLOY.md)"
    )
    parser.add_argument("--wait", type=float, default=60.0, help="seconds to wait for the server to come up")
    parser.add_argument(
        "--reconnect",
        action="store_true",
        help="when the server is lost or shut down, wait up to --wait seconds for it to come back and join again",
    )
    parser.add_argument(
        "--inline",
        action="store_true",
        help="decide in zenoh's receiving thread: one thread hand-off fewer per cycle (sync mode; a policy slower "
        "than a realtime cycle then lags instead of skipping to the newest observation)",
    )
    parser.epilog = (
        f"exit codes: 0 the match is over (or the server was shut down); {LOST} the server was lost "
        "(its liveliness token went without an end, or it did not come back within --wait with --reconnect) "
        "or the seat was taken over; 1 the join failed; 2 the policy does not fit the seat."
    )


LOST = 3  #: the exit code when the server was lost
#: end reasons that are not the server's own end of the match: the agent lost its server or its seat
LOST_REASONS = ("server down", "timeout", "replaced by a rejoin", "join void")


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def _read_credentials(path: Path | None) -> dict | None:
    """A token file's seat and key; None (and a message) for a file this version cannot use."""
    if path is None or not path.exists():
        return None
    try:
        credentials = json.loads(path.read_text())
        bytes.fromhex(credentials["key"])
        int(credentials["seat"])
        return credentials
    except (ValueError, KeyError, TypeError, UnicodeDecodeError):
        print(f"touchline play: {path} holds no seat key of protocol 2: joining afresh", flush=True)
        return None


def _write_credentials(path: Path, credentials: dict) -> None:
    """Written owner-only from the start: the key is the seat."""
    descriptor = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(descriptor, "w") as file:
        json.dump(credentials, file)
    os.chmod(path, 0o600)


def _join(client: Client, token_path: Path | None, check) -> object:
    """Join (rejoin with a saved key); a key the server refuses is dropped and the agent joins afresh."""
    try:
        return client.join(check=check)
    except JoinError as error:
        if error.code != "bad_proof" or client.rejoin is None:
            raise
        print(f"touchline play: the server refused the saved seat key ({error}); joining afresh", flush=True)
        if token_path is not None:
            token_path.unlink(missing_ok=True)
        client.rejoin = None
        return client.join(check=check)


def run(args: argparse.Namespace) -> int:
    kind = seat_kind(args.policy)
    policy = None if kind == "arena" else resolve_policy(args.policy)  # a broken checkpoint fails before joining
    token_path = Path(args.token_file) if args.token_file else None
    credentials = _read_credentials(token_path)
    team = {"base_left": "offense", "base_right": "defense"}.get(args.team, args.team)
    client = Client(
        args.connect or [DEFAULT_ENDPOINT],
        server=args.server,
        match=args.match,
        team=team,
        role=args.role,
        unum=args.unum,
        rejoin=credentials,
        name=args.name or args.policy,
        wait_s=args.wait,
        zenoh_config_file=args.zenoh_config,
        on_waiting=lambda what: print(f"touchline play: waiting for the server ({what})", flush=True),
    )
    signal.signal(signal.SIGTERM, _interrupt)  # leave cleanly: close the session, drop the token
    # the modules and the policy live as long as the process: frozen out of the collector, a full
    # collection no longer walks them in the middle of a cycle (tens of ms while the server waits).
    # Before the join: the collection itself must not delay the first cycle either.
    gc.collect()
    gc.freeze()
    played = False
    try:
        while True:
            code = _play_once(args, kind, policy, client, token_path)
            if code is not None:
                return code
            played = True
            print(f"touchline play: waiting up to {args.wait:g} s for the server to come back", flush=True)
    except (MirrorDiverged, Misfit) as error:
        print(f"touchline play: {error}", file=sys.stderr)
        return 2
    except JoinError as error:
        print(f"touchline play: {error}", file=sys.stderr)
        return LOST if played else 1
    finally:
        client.close()


class Misfit(RuntimeError):
    """The policy cannot play the seat granted (another observation size, an arena policy on HFO...)."""


def _play_once(args, kind, policy, client: Client, token_path: Path | None) -> int | None:
    """Join, play to the end of the match; the exit code, or None to join again (``--reconnect``)."""

    def check(seat) -> None:  # before the agent declares its presence: a misfit never holds the seat
        if (seat.kind == "arena") != (kind == "arena") and kind != "any":
            raise Misfit(
                f"{args.policy} plays {kind} seats; this server plays "
                f"{'an arena' if seat.kind == 'arena' else 'HFO'}: left before taking seat {seat.index}"
            )
        if seat.kind != "arena":
            try:
                policy.reset(seat.spec, seed=0)
            except Exception as error:
                raise Misfit(f"{args.policy} cannot play seat {seat.index}: {error}") from None

    rejoining = client.rejoin is not None
    seat = _join(client, token_path, check)
    if token_path is not None:
        _write_credentials(token_path, seat.credentials)
    mirror = None
    if seat.kind == "arena":
        layout = "x".join(str(n) for n in seat.layout["shape"])
        print(
            f"touchline play: {'rejoined' if rejoining and seat.reply['rejoined'] else 'joined'} seat "
            f"{seat.index}: arena {seat.arena['task']} {seat.arena['kwargs'] or ''}, {layout} uint8 frames",
            flush=True,
        )
        if policy is None:
            mirror = ArenaMirror(seat.arena)
            policy = resolve_policy(args.policy, arena=mirror.env)
    else:
        print(
            f"touchline play: {'rejoined' if seat.reply['rejoined'] else 'joined'} seat {seat.index}: {seat.team} "
            f"{seat.unum}{' (goalie)' if seat.goalie else ''}, {seat.spec.observation_size} "
            f"{seat.spec.features}-level features",
            flush=True,
        )
    results = client.play(policy, mirror=mirror, inline=args.inline)
    counts: dict[str, int] = {}
    for result in results:
        counts[result["status"]] = counts.get(result["status"], 0) + 1
    late = client.error_counts.get("late", 0)
    reason = client.end_reason or "ended"
    print(
        f"touchline play: {reason}; {len(results)} trials here: "
        f"{', '.join(f'{k} {v}' for k, v in sorted(counts.items())) or 'none'}; late actions: {late}"
        + (f"; dropped messages: {dict(client.rejected)}" if client.rejected else ""),
        flush=True,
    )
    if seat.kind == "arena":
        steps = [result["result"]["steps"] for result in results if "result" in result]
        print(f"touchline play: steps per round: {' '.join(map(str, steps))}", flush=True)
    lost = reason.startswith(LOST_REASONS)
    if args.reconnect and (lost or reason.startswith("server shutdown")):
        return None
    return LOST if lost else 0
