"""``touchline play``: connect a policy to a running server as a network agent (an HFO seat or an
arena seat; the arena teachers (``teachers.ARENA_TEACHERS``) play on an ``agents.client.ArenaMirror``
of the served arena)."""

from __future__ import annotations

import argparse
import gc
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
        help="keep the seat token here; if the file exists, rejoin the seat it names (after a crash)",
    )
    parser.add_argument(
        "--zenoh-config", metavar="FILE", help="zenoh JSON5 config to start from (TLS, user/password; docs/DEPLOY.md)"
    )
    parser.add_argument("--wait", type=float, default=60.0, help="seconds to wait for the server to come up")


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def run(args: argparse.Namespace) -> int:
    kind = seat_kind(args.policy)
    policy = None if kind == "arena" else resolve_policy(args.policy)  # a broken checkpoint fails before joining
    token_path = Path(args.token_file) if args.token_file else None
    token = token_path.read_text().strip() if token_path and token_path.exists() else None
    team = {"base_left": "offense", "base_right": "defense"}.get(args.team, args.team)
    client = Client(
        args.connect or [DEFAULT_ENDPOINT],
        server=args.server,
        match=args.match,
        team=team,
        role=args.role,
        unum=args.unum,
        token=token,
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
    try:
        seat = client.join()
        if token_path is not None:
            token_path.write_text(seat.token)
            os.chmod(token_path, 0o600)
        mirror = None
        if seat.kind == "arena":
            layout = "x".join(str(n) for n in seat.layout["shape"])
            print(
                f"touchline play: {'rejoined' if token else 'joined'} seat {seat.index}: arena "
                f"{seat.arena['task']} {seat.arena['kwargs'] or ''}, {layout} uint8 frames",
                flush=True,
            )
            if kind == "hfo":
                print(f"touchline play: {args.policy} plays HFO seats; this server plays an arena", file=sys.stderr)
                return 2
            if policy is None:
                mirror = ArenaMirror(seat.arena)
                policy = resolve_policy(args.policy, arena=mirror.env)
        else:
            if kind == "arena":
                print(f"touchline play: {args.policy} plays arena seats; this server plays HFO", file=sys.stderr)
                return 2
            print(
                f"touchline play: {'rejoined' if token else 'joined'} seat {seat.index}: {seat.team} {seat.unum}"
                f"{' (goalie)' if seat.goalie else ''}, {seat.spec.observation_size} {seat.spec.features}-level "
                "features",
                flush=True,
            )
        results = client.play(policy, mirror=mirror)
        counts: dict[str, int] = {}
        for result in results:
            counts[result["status"]] = counts.get(result["status"], 0) + 1
        late = client.error_counts.get("late", 0)
        print(
            f"touchline play: {getattr(client, 'end_reason', 'ended')}; {len(results)} trials here: "
            f"{', '.join(f'{k} {v}' for k, v in sorted(counts.items())) or 'none'}; late actions: {late}",
            flush=True,
        )
        if seat.kind == "arena":
            steps = [result["result"]["steps"] for result in results if "result" in result]
            print(f"touchline play: steps per round: {' '.join(map(str, steps))}", flush=True)
        return 0
    except MirrorDiverged as error:
        print(f"touchline play: {error}", file=sys.stderr)
        return 1
    except JoinError as error:
        print(f"touchline play: {error}", file=sys.stderr)
        return 1
    finally:
        client.close()
