"""``touchline play``: connect a policy to a running server as a network agent (an HFO seat or an
arena seat; the arena teachers (``teachers.ARENA_TEACHERS``) play on an ``agents.client.ArenaMirror``
of the served arena)."""

from __future__ import annotations

import argparse
import copy
import gc
import json
import os
import signal
import sys
from collections import Counter
from pathlib import Path

import numpy as np

from agents.client import ArenaMirror, Client, JoinError, MirrorDiverged, Team, action_set_for
from agents.policies import SPEC_HELP, resolve_policy, seat_kind
from sim.hfo import HFOConfig
from sim.server import DEFAULT_ENDPOINT


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--policy",
        required=True,
        action="append",
        help=f"the policy: {SPEC_HELP}. Given several times (HFO seats): one seat of --team per policy, all "
        "played from this one process over one zenoh session (a team client); --role is the first seat's, the "
        "others ask for field players",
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
    parser.add_argument(
        "--observation-encoding",
        choices=("f64", "f64-base64", "json"),
        default="f64",
        help='how HFO observations travel (docs/PROTOCOL.md, "Encoding"; default f64: the vector\'s bytes)',
    )
    parser.add_argument(
        "--action-set",
        choices=("auto", "low", "high", "mid"),
        default="auto",
        help='the action set the seat plays in (docs/PROTOCOL.md, "Action sets"; default auto: "high" for a '
        "high-level policy, which sends its decisions and the server plays them from the seat's view, else low)",
    )
    parser.add_argument("--wait", type=float, default=60.0, help="seconds to wait for the server to come up")
    parser.add_argument(
        "--no-bundle",
        action="store_true",
        help="several --policy: each seat gets its own messages and decides in a thread of its own, instead of "
        'one observation and one action message a cycle for the team (docs/PROTOCOL.md, "Bundles")',
    )
    parser.add_argument(
        "--reconnect",
        action="store_true",
        help="when the server is lost or shut down, wait up to --wait seconds for it to come back and join again",
    )
    hand_off = parser.add_mutually_exclusive_group()
    hand_off.add_argument(
        "--inline",
        dest="inline",
        action="store_const",
        const=True,
        help="decide in zenoh's receiving thread, in realtime mode too (the default in sync mode: one thread "
        "hand-off fewer per cycle; a policy slower than a realtime cycle then lags instead of skipping to the "
        "newest observation)",
    )
    hand_off.add_argument(
        "--queued",
        dest="inline",
        action="store_const",
        const=False,
        help="hand every observation to the main thread, which acts on the newest one (the default in realtime mode)",
    )
    parser.epilog = (
        f"exit codes: 0 the match is over (or the server was shut down); {LOST} the server was lost "
        "(its liveliness token went without an end, or it did not come back within --wait with --reconnect) "
        "or the seat was taken over; 1 the join failed; 2 the policy does not fit the seat."
    )


LOST = 3  #: the exit code when the server was lost
#: end reasons that are not the server's own end of the match: the agent lost its server or its seat
LOST_REASONS = ("server down", "timeout", "replaced by a rejoin", "join void")


def warm_up(policy, spec, cycles: int = 16) -> None:
    """Run a copy of ``policy`` on ``cycles`` made-up observations of ``spec``'s size, so that what it
    compiles or loads on its first decisions (the engine's compiled helpers take seconds to load in a
    fresh process) is loaded before the agent holds a seat, not in the match's first cycle, where the
    server waits for it (and a first action later than the deadline would be played as NOOP). The
    copy is dropped: the policy itself is untouched. A policy that cannot be copied or that fails
    on made-up input is simply not warmed."""
    try:
        player = copy.deepcopy(policy)
        player.reset(spec, seed=0)
        rng = np.random.default_rng(0)
        for _ in range(cycles):
            observation = rng.uniform(-1.0, 1.0, spec.observation_size)
            observation[rng.random(spec.observation_size) < 0.2] = 1.0  # validity flags set now and then
            player.act(observation)
    except Exception:
        pass


def _action_set(choice: str, policy) -> str:
    """``--action-set``: ``auto`` is the policy's own (``agents.client.action_set_for``); an arena
    seat has one set."""
    if policy is None:
        return "low"
    return action_set_for(policy) if choice == "auto" else choice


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
    if len(args.policy) > 1:
        return _run_team(args)
    args.policy = args.policy[0]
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
        observation_encoding=args.observation_encoding,
        action_set=_action_set(args.action_set, policy),
        on_waiting=lambda what: print(f"touchline play: waiting for the server ({what})", flush=True),
    )
    signal.signal(signal.SIGTERM, _interrupt)  # leave cleanly: close the session, drop the token
    # the modules and the policy live as long as the process: frozen out of the collector, a full
    # collection no longer walks them in the middle of a cycle (tens of ms while the server waits).
    # Before the join: the collection itself must not delay the first cycle either.
    if policy is not None:  # before the join: the first load can take longer than a reservation waits
        specs = HFOConfig(offense=1, defense=1).seat_specs()
        warm_up(policy, specs[1] if team == "defense" else specs[0])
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
            warm_up(policy, seat.spec)  # quick now: the seat's own size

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
    counts: Counter[str] = Counter()
    steps: list[int] = []  # an arena's steps per round (a round is long; a trial of HFO is not kept)

    def ended(result: dict) -> None:
        counts[result["status"]] += 1
        if "result" in result:
            steps.append(result["result"]["steps"])

    client.play(policy, mirror=mirror, inline=args.inline, on_result=ended)
    late = client.error_counts.get("late", 0)
    reason = client.end_reason or "ended"
    print(
        f"touchline play: {reason}; {counts.total()} trials here: "
        f"{', '.join(f'{k} {v}' for k, v in sorted(counts.items())) or 'none'}; late actions: {late}"
        + (f"; dropped messages: {dict(client.rejected)}" if client.rejected else ""),
        flush=True,
    )
    if seat.kind == "arena":
        print(f"touchline play: steps per round: {' '.join(map(str, steps))}", flush=True)
    lost = reason.startswith(LOST_REASONS)
    if args.reconnect and (lost or reason.startswith("server shutdown")):
        return None
    return LOST if lost else 0


def _run_team(args: argparse.Namespace) -> int:
    """Several HFO seats of one team from this process (``agents.client.Team``)."""
    refused = [flag for flag, value in (("--token-file", args.token_file), ("--unum", args.unum)) if value is not None]
    refused += ["--reconnect"] if args.reconnect else []
    problem = None
    if refused:
        problem = f"{', '.join(refused)} play(s) one seat: not with several --policy"
    elif args.team is None:
        problem = "several --policy play seats of one team: give --team"
    elif any(seat_kind(spec) == "arena" for spec in args.policy):
        problem = "several --policy play HFO seats; an arena has one seat"
    if problem is not None:
        print(f"touchline play: {problem}", file=sys.stderr)
        return 2
    policies = [resolve_policy(spec) for spec in args.policy]
    team = {"base_left": "offense", "base_right": "defense"}.get(args.team, args.team)
    roles = [args.role] + ["player" if args.role == "goalie" else args.role] * (len(policies) - 1)
    specs = HFOConfig(offense=1, defense=1).seat_specs()
    for policy in policies:
        warm_up(policy, specs[1] if team == "defense" else specs[0])
    client = Team(
        args.connect or [DEFAULT_ENDPOINT],
        team=team,
        roles=roles,
        server=args.server,
        match=args.match,
        name=args.name or "+".join(args.policy),
        wait_s=args.wait,
        zenoh_config_file=args.zenoh_config,
        observation_encoding=args.observation_encoding,
        action_sets=[_action_set(args.action_set, policy) for policy in policies],
        on_waiting=lambda what: print(f"touchline play: waiting for the server ({what})", flush=True),
        bundle=False if args.no_bundle else None,
    )
    signal.signal(signal.SIGTERM, _interrupt)

    def check(number: int, seat) -> None:
        if seat.kind == "arena":
            raise Misfit("several --policy play HFO seats; this server plays an arena: left before taking a seat")
        try:
            policies[number].reset(seat.spec, seed=0)
        except Exception as error:
            raise Misfit(f"{args.policy[number]} cannot play seat {seat.index}: {error}") from None
        warm_up(policies[number], seat.spec)

    gc.collect()
    gc.freeze()
    try:
        seats = client.join(check)
        for spec, seat in zip(args.policy, seats, strict=True):
            print(
                f"touchline play: joined seat {seat.index}: {seat.team} {seat.unum}"
                f"{' (goalie)' if seat.goalie else ''} with {spec}, {seat.spec.observation_size} "
                f"{seat.spec.features}-level features",
                flush=True,
            )
        if client.bundle:
            print(f"touchline play: seats {', '.join(str(s.index) for s in seats)} in one bundle", flush=True)
        counts: list[Counter[str]] = [Counter() for _ in seats]
        client.play(policies, inline=args.inline, on_result=lambda n, result: counts[n].update((result["status"],)))
        reason = client.clients[0].end_reason or "ended"
        for seat, member, seen in zip(seats, client.clients, counts, strict=True):
            print(
                f"touchline play: seat {seat.index}: {seen.total()} trials: "
                f"{', '.join(f'{k} {v}' for k, v in sorted(seen.items())) or 'none'}; "
                f"late actions: {member.error_counts.get('late', 0)}"
                + (f"; dropped messages: {dict(member.rejected)}" if member.rejected else ""),
                flush=True,
            )
        if client.rejected:
            print(f"touchline play: dropped bundle messages: {client.rejected}", flush=True)
        print(f"touchline play: {reason}", flush=True)
        return LOST if reason.startswith(LOST_REASONS) else 0
    except Misfit as error:
        print(f"touchline play: {error}", file=sys.stderr)
        return 2
    except JoinError as error:
        print(f"touchline play: {error}", file=sys.stderr)
        return 1
    finally:
        client.close()
