"""``touchline serve`` of a full-match config: a ``[match]`` table (``sim.server.MatchConfig``) and
``[serve]``; ``touchline serve`` hands a config with ``[match]`` here::

    [match]
    half_time = 3000          # cycles per half; extra_half_time, nr_extra_halfs (default 0) too
    left_players = 11         # players per side, 1..11
    right_players = 11
    matches = 1               # match k is seeded trial_seed(seed, k)
    seed = 0
    left = "remote"           # "remote": a team client joins (touchline play-team), or a
    right = "remote"          #   teachers.teams team the server plays in-process
    fallback = "formation"    # plays a remote seat whose client is gone (or never came): a team or "none"
    wait_s = 0                # > 0: start without the missing seats after that many seconds

Every refusal names the file, the table and the key (``sim.config``). See examples/serve_match.toml
and docs/PROTOCOL.md, "Full matches"."""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import sys
from pathlib import Path

from league.commands.serve import _marked, _options, _report_errors, _serve
from league.season import make_team
from sim.config import ConfigError, check_tables, load_toml
from sim.match import LEFT, RIGHT
from sim.server import MatchConfig, MatchServer, MatchSession, MatchSessionRecord, ServeOptions

MATCH_TABLES = ("match", "serve")


def load_match_session(path: str) -> tuple[MatchConfig, ServeOptions]:
    """Read a full-match serve config: (match config, serve options)."""
    data = load_toml(path)
    extra = sorted(set(data) & {"hfo", "server", "arena", "seats"})
    if extra:
        raise ConfigError(
            f"{path}: a full-match session takes no [{'] or ['.join(extra)}] table (who plays is in [match])"
        )
    check_tables(data, MATCH_TABLES, path)
    config = MatchConfig.from_mapping(data.get("match", {}), f"{path} [match]")
    options = ServeOptions.from_mapping(data.get("serve", {}), f"{path} [serve]")
    return config, options


def seat_policies(session: MatchSession, config: MatchConfig) -> tuple[list, dict]:
    """The server's seats (None: remote; a team's seat stand-in: played in-process) and fallbacks."""
    seats: list = []
    fallback: dict = {}
    first = 0
    for side, who, count in ((LEFT, config.left, config.left_players), (RIGHT, config.right, config.right_players)):
        if who == "remote":
            seats += [None] * count
            if config.fallback != "none":
                players = session.team_policies(side, make_team(config.fallback))
                fallback.update({first + k: player for k, player in enumerate(players)})
        else:
            seats += session.team_policies(side, make_team(who))
        first += count
    return seats, fallback


def run_match(args: argparse.Namespace) -> int:
    config, options = load_match_session(args.config)
    config = dataclasses.replace(
        config, **{k: v for k, v in (("matches", args.trials), ("seed", args.seed)) if v is not None}
    )
    options = _options(args, options)
    if args.trajectories or args.live or args.live_save:
        print(
            "touchline serve: --trajectories and --live are for HFO sessions (a full match keeps --match-logs)",
            file=sys.stderr,
        )
        return 2
    logs = Path(args.match_logs) if args.match_logs else None
    session = MatchSession(config, logs=logs is not None)
    try:
        seats, fallback = seat_policies(session, config)
    except ValueError as error:
        print(f"touchline serve: {error}", file=sys.stderr)
        return 2
    if not args.quiet:
        logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s", stream=sys.stderr)
    results = open(args.results, "a", encoding="utf-8") if args.results else None
    totals = {"cycles": 0}

    def on_trial(record: MatchSessionRecord) -> None:
        totals["cycles"] += record.cycles
        summary = _marked(record.summary(), server)
        print(
            f"match {record.trial}: {record.teams[0]} {record.score[0]} : {record.score[1]} {record.teams[1]} "
            f"({record.cycles} cycles, seed {record.seed})",
            flush=True,
        )
        if results is not None:
            results.write(json.dumps(summary) + "\n")
            results.flush()
        if logs is not None and record.log is not None:
            from sim import match_log

            match_log.write(logs / f"match_{record.trial}.npz", record.log)

    server = MatchServer(session, seats, options=options, fallback=fallback, on_trial=on_trial, keep_records=False)
    remote = [side for side, who in (("left", config.left), ("right", config.right)) if who == "remote"]
    left, right = config.players
    elapsed = _serve(
        server,
        options,
        [results],
        f"full match {left}v{right}, {config.matches} matches, half_time {config.half_time}, seed {config.seed}, "
        f"{options.mode} mode; remote teams: {', '.join(remote) or 'none'}; fallback {config.fallback}",
    )
    if elapsed is None:
        return 1
    print(
        f"full match {left}v{right}, {server.trials_played} matches, seed {config.seed} ({elapsed:.1f} s, "
        f"{totals['cycles'] / max(elapsed, 1e-9):.0f} cycles/s)"
    )
    if logs is not None:
        print(f"match logs: {logs}/match_<k>.npz (touchline replay)")
    _report_errors(server)
    return 0
