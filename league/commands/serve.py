"""``touchline serve``: run an HFO, arena or full-match session whose remote seats are played by network agents.

The config file has ``[hfo]`` (HFO's options: ``sim.hfo.HFOConfig``), ``[server]`` (rcssserver's
physical parameters: ``sim.params.ServerParams``, rcssserver 15's defaults), ``[serve]`` (names,
mode, deadlines, limits, endpoints: ``sim.server.ServeOptions``) and ``[seats]``; docs/DEPLOY.md,
"The server's config file", lists them::

    [seats]
    offense = ["remote"]          # one entry per offense player: "remote" or a policy name
    defense = ["goalie"]          # the first defender is the goalie
    fallback = "noop"             # who plays a remote seat whose agent is gone: "noop" or a policy

An arena session has ``[arena]`` (``sim.server.ArenaConfig``: task, size, start, target,
step_limit, rounds, seed) instead of ``[hfo]`` and ``[server]``, and one seat::

    [seats]
    arena = "remote"              # "remote", an arena teacher (grid-teacher, room-teacher,
                                  # room-teacher-memoryless) or module:Class
    fallback = "noop"             # "noop": a departed agent's round waits for it; or a policy

A full match has ``[match]`` (``sim.server.MatchConfig``) and ``[serve]`` only: league/commands/serve_match.py.

Any other table is refused, and so is a key, type or range that does not fit (``sim.config``). See
examples/serve_1v1.toml, examples/serve_grid.toml and docs/PROTOCOL.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import gc
import json
import logging
import signal
import sys
import time
from collections import Counter
from dataclasses import dataclass

import numpy as np

from agents.policies import resolve_policy
from league.stats import format_table, summarize_counts, wilson_interval
from sim.config import ConfigError, check_tables, from_mapping, load_toml
from sim.hfo import HFOConfig, TrialRecord
from sim.params import ServerParams
from sim.server import ArenaConfig, ArenaRecord, ArenaSession, MatchServer, ServeOptions
from sim.server.arena_session import FAILURE, SUCCESS, TIMEOUT


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--config",
        required=True,
        help="TOML file with [hfo] (or [arena]), [server] (physics: sim.params.ServerParams), [serve] and [seats] "
        '(docs/DEPLOY.md, "The server\'s config file")',
    )
    parser.add_argument(
        "--listen",
        action="append",
        metavar="ENDPOINT",
        help="zenoh endpoint to listen on (repeatable; default tcp/127.0.0.1:7450, loopback only)",
    )
    parser.add_argument(
        "--connect",
        action="append",
        metavar="ENDPOINT",
        help="zenoh endpoint to connect to, e.g. a router tcp/10.0.0.5:7447 (repeatable)",
    )
    parser.add_argument(
        "--zenoh-config",
        metavar="FILE",
        help="zenoh JSON5 config to start from (TLS, user/password, access control; docs/DEPLOY.md)",
    )
    parser.add_argument("--server", help="server name in the keys (default from [serve], else 'touchline')")
    parser.add_argument("--match", help="match name in the keys (default from [serve], else 'match')")
    parser.add_argument("--mode", choices=("sync", "realtime"), help="override [serve] mode")
    parser.add_argument("--deadline-ms", type=float, help="sync mode: longest wait for an action")
    parser.add_argument("--trials", type=int, help="override [hfo] trials (or [arena] rounds)")
    parser.add_argument("--seed", type=int, help="override [hfo] seed (or [arena] seed)")
    parser.add_argument("--results", metavar="FILE", help="append one JSON line per trial as trials end")
    parser.add_argument("--trajectories", metavar="FILE.npz", help="save every trial's trajectory at the end")
    parser.add_argument(
        "--match-logs",
        metavar="DIR",
        help="full matches ([match]): write each match's log to DIR/match_<k>.npz (sim.match_log; touchline replay)",
    )
    parser.add_argument("--quiet", action="store_true", help="no per-event log lines on stderr")
    parser.add_argument(
        "--live",
        action="store_true",
        help="stream the session to a Rerun viewer (started "
        "bound to 127.0.0.1, or the one already on --live-port), drawn as replays are",
    )
    parser.add_argument("--live-save", metavar="PATH.rrd", help="stream the session to an .rrd file instead")
    parser.add_argument("--live-port", type=int, default=9876, help="the live viewer's port (default 9876)")


@dataclass(frozen=True)
class HFOSeats:
    """The ``[seats]`` table of an HFO session: one name per player, "remote" or a policy."""

    offense: tuple[str, ...] = ("remote",)
    defense: tuple[str, ...] = ("goalie",)  #: the first defender is the goalie
    fallback: str = "noop"  #: plays a remote seat whose agent is gone: "noop" or a policy


@dataclass(frozen=True)
class ArenaSeats:
    """The ``[seats]`` table of an arena session: its one seat."""

    arena: str = "remote"  #: "remote", an arena teacher or module:Class
    fallback: str = "noop"  #: "noop": a departed agent's round waits for it; or a policy


HFO_TABLES = ("hfo", "server", "serve", "seats")
ARENA_TABLES = ("arena", "serve", "seats")


def load_session(path: str) -> tuple[HFOConfig, ServerParams, ServeOptions, list[str], str]:
    """Read a serve config: (hfo config, physics, serve options, one seat name per player, fallback)."""
    data = load_toml(path, tables=HFO_TABLES)
    seats = from_mapping(HFOSeats, data.get("seats", {}), f"{path} [seats]")
    hfo = data.get("hfo", {})
    if isinstance(hfo, dict):
        for team in ("offense", "defense"):
            named = len(getattr(seats, team))
            if team in hfo and hfo[team] != named:
                raise ConfigError(f"{path} [hfo] {team} = {hfo[team]} but [seats] {team} names {named} seat(s)")
        hfo = {**hfo, "offense": len(seats.offense), "defense": len(seats.defense)}
    config = HFOConfig.from_mapping(hfo, f"{path} [hfo]")
    options = ServeOptions.from_mapping(data.get("serve", {}), f"{path} [serve]")
    params = ServerParams.from_mapping(data.get("server", {}), f"{path} [server]")
    return config, params, options, [*seats.offense, *seats.defense], seats.fallback


def load_arena_session(path: str) -> tuple[ArenaConfig, ServeOptions, str, str]:
    """Read an arena serve config: (arena config, serve options, the seat's name, fallback)."""
    data = load_toml(path)
    extra = sorted(set(data) & {"hfo", "server"})
    if extra:
        raise ConfigError(f"{path}: an arena session takes no [{'] or ['.join(extra)}] table")
    check_tables(data, ARENA_TABLES, path)
    seats = from_mapping(ArenaSeats, data.get("seats", {}), f"{path} [seats]")
    config = ArenaConfig.from_mapping(data.get("arena", {}), f"{path} [arena]")
    options = ServeOptions.from_mapping(data.get("serve", {}), f"{path} [serve]")
    return config, options, seats.arena, seats.fallback


def _options(args: argparse.Namespace, options: ServeOptions) -> ServeOptions:
    options = options.replace(
        server=args.server,
        match=args.match,
        mode=args.mode,
        deadline_ms=args.deadline_ms,
        listen=tuple(args.listen) if args.listen else None,
        connect=tuple(args.connect) if args.connect else None,
        zenoh_config=args.zenoh_config,
    )
    if args.connect and not args.listen:
        options = options.replace(listen=())  # a client of a router listens nowhere itself
    return options


def _open(server: MatchServer, options: ServeOptions) -> bool:
    try:
        server.open()
    except Exception as error:  # a taken port, a bad endpoint
        print(
            f"touchline serve: cannot open zenoh on {', '.join(options.listen or options.connect)}: {error}",
            file=sys.stderr,
        )
        return False
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda number, frame: server.stop(f"server shutdown ({signal.Signals(number).name})"))
    where = ", ".join(options.listen) if options.listen else "nowhere (connected to " + ", ".join(options.connect) + ")"
    print(f"touchline serve: listening on {where}; keys {server.keys.base}/...", flush=True)
    return True


def _marked(summary: dict, server: MatchServer) -> dict:
    """A trial's results line: with ``agentless_seats`` when a remote seat's agent had no action
    accepted in it (nobody came, or a client that could not play left): its play was the fallback's."""
    seats = server.agentless.get(summary["trial"])
    return {**summary, "agentless_seats": seats} if seats else summary


def _report_errors(server: MatchServer) -> None:
    status = server.status()
    errors = {f"seat {s['seat']}": s["errors"] for s in status["seats"] if s["errors"]}
    if errors:
        print(f"refused messages: {json.dumps(errors)}")
    if status["bundle_errors"]:
        print(f"refused bundle messages: {json.dumps(status['bundle_errors'])}")
    agentless = server.agentless
    if agentless:
        seats = sorted({seat for found in agentless.values() for seat in found})
        print(
            f"agentless trials: {len(agentless)} of {server.trials_played} had a remote seat without its agent "
            f"(seats {', '.join(map(str, seats))}: played by the fallback; marked agentless_seats in --results)"
        )
    if server.stop_reason:
        print(f"touchline serve: stopped early: {server.stop_reason}")


def _serve(server: MatchServer, options, closers: list, ready: str) -> float | None:
    """Open the server, say it is ready, run every trial, close it and ``closers`` (None entries are
    skipped). Returns the seconds it ran, or None when it could not open."""
    # what exists now (modules, the game) lives as long as the process: frozen out of the collector, a
    # full collection no longer walks ~10^5 objects in the middle of a cycle (tens of ms, every agent
    # waits). Before opening: no agent can be waiting for the collection itself.
    gc.collect()
    gc.freeze()
    if not _open(server, options):
        for closer in closers:
            if closer is not None:
                closer.close()
        return None
    print(f"touchline serve: ready: {ready}", flush=True)
    started = time.perf_counter()
    try:
        server.run()
    finally:
        server.close()
        for closer in closers:
            if closer is not None:
                closer.close()
    return time.perf_counter() - started


def run_arena(args: argparse.Namespace) -> int:
    """An arena session: one seat, rounds of a navigation task (``[arena]``)."""
    config, options, name, fallback_name = load_arena_session(args.config)
    config = dataclasses.replace(
        config, **{k: v for k, v in (("rounds", args.trials), ("seed", args.seed)) if v is not None}
    )
    options = _options(args, options)
    if args.trajectories or args.live or args.live_save:
        print("touchline serve: --trajectories and --live are for HFO sessions", file=sys.stderr)
        return 2
    session = ArenaSession(config)
    try:
        seats = [None if name == "remote" else resolve_policy(name, arena=session.env)]
        fallback = (
            {0: resolve_policy(fallback_name, arena=session.env)}
            if name == "remote" and fallback_name != "noop"
            else {}
        )
    except ValueError as error:
        print(f"touchline serve: {error}", file=sys.stderr)
        return 2
    if not args.quiet:
        logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s", stream=sys.stderr)
    counts: Counter = Counter()
    totals = {"steps": 0, "score": 0}
    results = open(args.results, "a", encoding="utf-8") if args.results else None

    def on_trial(record: ArenaRecord) -> None:
        counts[record.outcome] += 1
        totals["steps"] += record.steps
        totals["score"] += record.score or 0
        if results is not None:
            results.write(json.dumps(_marked(record.summary(), server)) + "\n")
            results.flush()

    server = MatchServer(session, seats, options=options, fallback=fallback, on_trial=on_trial, keep_records=False)
    layout = "x".join(str(n) for n in session.shape)
    elapsed = _serve(
        server,
        options,
        [results],
        f"arena {config.task} {config.env_kwargs() or ''}, {config.rounds} rounds, seed {config.seed}, "
        f"{options.mode} mode, {layout} uint8 frames; remote seats: "
        f"{'arena 1' if name == 'remote' else 'none'}",
    )
    if elapsed is None:
        return 1
    played = server.trials_played
    print(
        f"arena {config.task}, {played} rounds, seed {config.seed} ({elapsed:.1f} s, "
        f"{totals['steps'] / max(elapsed, 1e-9):.0f} steps/s), {name}"
    )
    for outcome in (SUCCESS, FAILURE, TIMEOUT):
        low, high = wilson_interval(counts[outcome], played)
        print(
            f"  {outcome:<8} {counts[outcome]:>5}  {100 * counts[outcome] / max(played, 1):6.2f}% "
            f"[{100 * low:5.1f}, {100 * high:5.1f}]"
        )
    print(
        f"  mean steps {totals['steps'] / max(played, 1):.1f}"
        + (f", mean score {totals['score'] / max(played, 1):.2f}" if config.task.endswith("Disks-v0") else "")
    )
    _report_errors(server)
    return 0


def run(args: argparse.Namespace) -> int:
    document = load_toml(args.config)
    if "match" in document:  # a full match: league/commands/serve_match.py
        from league.commands.serve_match import run_match

        return run_match(args)
    if args.match_logs:
        print("touchline serve: --match-logs is for full matches (a [match] table)", file=sys.stderr)
        return 2
    if "arena" in document:
        return run_arena(args)
    config, params, options, names, fallback_name = load_session(args.config)
    config = config.replace(**{k: v for k, v in (("trials", args.trials), ("seed", args.seed)) if v is not None})
    options = _options(args, options)
    try:
        seats = [None if name == "remote" else resolve_policy(name) for name in names]
        fallback = {
            i: resolve_policy(fallback_name)
            for i, name in enumerate(names)
            if name == "remote" and fallback_name != "noop"
        }
    except ValueError as error:
        print(f"touchline serve: {error}", file=sys.stderr)
        return 2
    if not args.quiet:
        logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s", stream=sys.stderr)

    counts: Counter = Counter()
    totals = {"cycles": 0}
    results = open(args.results, "a", encoding="utf-8") if args.results else None
    trajectories: dict[str, np.ndarray] = {}

    def on_trial(record: TrialRecord) -> None:
        counts[record.outcome.name] += 1
        totals["cycles"] += record.cycles
        if results is not None:
            results.write(json.dumps(_marked(record.summary(), server)) + "\n")
            results.flush()
        if record.trajectory is not None:
            trajectories.update({f"trial{record.trial}/{key}": value for key, value in record.trajectory.items()})

    live = None
    if args.live or args.live_save:
        from league.live import LiveStream, spawn_viewer

        live = LiveStream(
            config,
            params,
            names,
            save=args.live_save,
            url=None if args.live_save else spawn_viewer(args.live_port),
            title=f"touchline serve {options.server}/{options.match}",
        )
    server = MatchServer(
        config,
        seats,
        params=params,
        options=options,
        fallback=fallback,
        on_trial=on_trial,
        record_trajectories=bool(args.trajectories),
        keep_records=False,
        sink=live,
    )
    remote = [f"{s.team} {s.unum}{' (goalie)' if s.goalie else ''}" for s in server.remote_seats]
    elapsed = _serve(
        server,
        options,
        [results, live],
        f"HFO {config.offense}v{config.defense}, {config.trials} trials, seed {config.seed}, "
        f"{options.mode} mode; remote seats: {', '.join(remote) or 'none'}",
    )
    if elapsed is None:
        return 1
    if args.trajectories:
        np.savez_compressed(args.trajectories, **trajectories)
    label = "+".join(names)
    print(
        f"HFO {config.offense}v{config.defense}, {server.trials_played} trials, seed {config.seed} "
        f"({elapsed:.1f} s, {totals['cycles'] / max(elapsed, 1e-9):.0f} cycles/s)"
    )
    print(format_table([(label, summarize_counts(counts, totals["cycles"]))]))
    if args.live_save:
        print(f"live recording: {args.live_save}")
    _report_errors(server)
    return 0
