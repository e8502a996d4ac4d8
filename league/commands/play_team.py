"""``touchline play-team``: play one team of a served full match (``touchline serve`` with a
``[match]`` table) from this process: every seat of ``--side`` over one zenoh session, in one
bundle (``agents.client.MatchTeamClient``); the team decides once a cycle for all of its players."""

from __future__ import annotations

import argparse
import gc
import signal
import sys

from agents.client import JoinError, MatchTeamClient
from league.season import make_team
from sim.server import DEFAULT_ENDPOINT
from sim.server.match_session import ENCODINGS, F64

LOST = 3  #: the exit code when the server was lost (as ``touchline play``'s)
LOST_REASONS = ("server down", "timeout", "replaced by a rejoin", "join void")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--team",
        required=True,
        help="the team: a teachers.teams name (formation, formation-weak, formation-strong, chasers), a "
        "learned team's checkpoint (.pt, python -m agents.match_team) or module:Class (any class whose "
        "instances have reset(side, players, seed) and act(views))",
    )
    parser.add_argument("--side", required=True, choices=("left", "right"), help="the side to play")
    parser.add_argument(
        "--connect",
        action="append",
        metavar="ENDPOINT",
        help=f"the server's (or a router's) zenoh endpoint (default {DEFAULT_ENDPOINT})",
    )
    parser.add_argument("--server", default="touchline", help="server name in the keys")
    parser.add_argument("--match", default="match", help="match name in the keys")
    parser.add_argument("--name", help="the team's name in the server's logs (default: --team)")
    parser.add_argument(
        "--zenoh-config", metavar="FILE", help="zenoh JSON5 config to start from (TLS, user/password; docs/DEPLOY.md)"
    )
    parser.add_argument("--wait", type=float, default=60.0, help="seconds to wait for the server to come up")
    parser.add_argument(
        "--encoding",
        choices=ENCODINGS,
        default=F64,
        help="how the views come: f64 (one float64 block per view, the default: the fastest) or json",
    )
    parser.epilog = (
        f"exit codes: 0 the match is over (or the server was shut down); {LOST} the server was lost; "
        "1 the join failed; 2 the team cannot be made."
    )


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def run(args: argparse.Namespace) -> int:
    try:
        team = make_team(args.team)
    except ValueError as error:
        print(f"touchline play-team: {error}", file=sys.stderr)
        return 2
    if not callable(getattr(team, "act", None)) or not callable(getattr(team, "reset", None)):
        print(f"touchline play-team: {args.team} has no reset(side, players, seed) and act(views)", file=sys.stderr)
        return 2
    client = MatchTeamClient(
        args.connect or [DEFAULT_ENDPOINT],
        side=args.side,
        server=args.server,
        match=args.match,
        name=args.name or args.team,
        wait_s=args.wait,
        zenoh_config_file=args.zenoh_config,
        observation_encoding=args.encoding,
        on_waiting=lambda what: print(f"touchline play-team: waiting for the server ({what})", flush=True),
    )
    signal.signal(signal.SIGTERM, _interrupt)
    gc.collect()
    gc.freeze()  # the modules and the team live as long as the process: no full collection mid-cycle
    try:
        seats = client.join()
        print(
            f"touchline play-team: joined seats {seats[0].index}..{seats[-1].index} of the {args.side} team "
            f"({len(seats)} players, one bundle) with {args.team}",
            flush=True,
        )
        results = client.play(team)
        for result in results:
            score = result["score"] or ["?", "?"]
            print(
                f"touchline play-team: match {result['trial']}: {score[0]} : {score[1]} "
                f"after {result['cycles']} cycles (seed {result['seed']})",
                flush=True,
            )
        reason = client.end_reason or "ended"
        errors = {k: v for k, v in client.error_counts().items() if k != "late"}
        print(
            f"touchline play-team: {reason}; {len(results)} matches here; {client.cycles} cycles played; "
            f"late actions: {client.late()}"
            + (f"; error replies: {errors}" if errors else "")
            + (f"; dropped messages: {dict(client.rejected)}" if client.rejected else "")
            + (f"; the team raised: {client.errors}" if client.errors else ""),
            flush=True,
        )
        return LOST if reason.startswith(LOST_REASONS) else 0
    except JoinError as error:
        print(f"touchline play-team: {error}", file=sys.stderr)
        return 1
    finally:
        client.close()
