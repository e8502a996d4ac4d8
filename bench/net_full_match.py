"""Network speed of a full match: formation v formation, 11 v 11, served over zenoh in sync mode
(``sim.server.MatchSession``, the server in this process) with each team a ``touchline play-team``
process (its eleven seats in one bundle), against the same match played in-process by
``sim.match_game.play_match`` on the same machine.

    python bench/net_full_match.py [--half-time 500] [--repeats 3] [--seed 5] [--encodings f64,json]

Each repeat plays the in-process match, then the served one, back to back (a busy spell of the
machine hits both), and checks that the served match ended as the in-process one (score and
cycles). Prints ``name: value`` lines, medians over the repeats with their spread (the slowest and
the fastest run): ``inprocess_full_match_cycles_per_s``, ``net_full_match_cycles_per_s`` (the
served match's cycles over the seconds from its first cycle to its end, joining left out) and
``net_full_match_ratio`` (net over in-process, per repeat, then the median), one set per
observation encoding the team clients ask for (``--encodings``: each repeat serves one match per
encoding, right after its in-process match, so that a busy spell hits them alike; the names get
``_json`` when more than one is measured, e.g. ``net_full_match_cycles_per_s_json``); then where a
served cycle's time goes, summed over the repeats: the game's step (engine, referees, perception, the views),
the wait for the two teams' actions (their decisions, the views' JSON on both ends, zenoh) and the
server's own rest (publishing, encoding the 22 views, checking the actions). ``--half-time 3000``
is a real match (about 6,100 cycles).
"""

from __future__ import annotations

import argparse
import gc
import os
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

from sim.match_game import play_match
from sim.server import MatchConfig, MatchServer, MatchSession, ServeOptions
from sim.trial import trial_seed
from teachers.teams import make_team

ROOT = Path(__file__).resolve().parents[1]


def free_endpoint() -> str:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{probe.getsockname()[1]}"


def in_process(config: MatchConfig) -> tuple[float, tuple, int]:
    record = play_match(
        make_team("formation"), make_team("formation"), rules=config.rules, seed=trial_seed(config.seed, 0)
    )
    return record.cycles / record.seconds, record.score, record.cycles


def served(config: MatchConfig, encoding: str = "f64") -> tuple[float, tuple, int, dict]:
    endpoint = free_endpoint()
    teams = [
        subprocess.Popen(
            [sys.executable, "-m", "league.cli", "play-team", "--team", "formation", "--side", side]
            + ["--connect", endpoint, "--encoding", encoding],
            cwd=ROOT,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        for side in ("left", "right")
    ]
    ended: list[float] = []
    try:
        session = MatchSession(config)
        options = ServeOptions(listen=(endpoint,), deadline_ms=30000)
        with MatchServer(
            session,
            [None] * 22,
            options=options,
            timing=True,
            on_trial=lambda record: ended.append(time.perf_counter()),
        ) as server:
            if not server.wait_for_seats(timeout=120):
                raise RuntimeError("the team clients did not join within 120 s")
            started = time.perf_counter()
            records = server.run()
            timing = server.timing
        for team in teams:
            output, _ = team.communicate(timeout=60)
            if team.returncode != 0 or "late actions: 0" not in output:
                raise RuntimeError(f"a team client failed or was late:\n{output}")
    finally:
        for team in teams:
            if team.poll() is None:
                team.kill()
    record = records[0]
    seconds = ended[0] - started
    split = {"step": timing["step"], "wait": timing["wait"], "seconds": seconds}
    return record.cycles / seconds, record.score, record.cycles, split


def spread(name: str, values: list[float], digits: int = 0) -> str:
    runs = ", ".join(f"{v:.{digits}f}" for v in values)
    return (
        f"{name}: {statistics.median(values):.{digits}f}  (spread {min(values):.{digits}f}..{max(values):.{digits}f}; "
        f"runs: {runs})"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--half-time", type=int, default=500, help="cycles per half (a real match: 3000)")
    parser.add_argument("--repeats", type=int, default=3, help="repeats (each: one in-process, one served match)")
    parser.add_argument(
        "--seed", type=int, default=5, help="the session's seed (the match is seeded trial_seed(seed, 0))"
    )
    parser.add_argument(
        "--encodings",
        default="f64",
        help="comma-separated observation encodings the team clients ask for (f64, json), each measured",
    )
    args = parser.parse_args()
    if args.half_time < 1 or args.repeats < 1:
        parser.error("--half-time and --repeats must be at least 1")
    encodings = args.encodings.split(",")
    if not encodings or any(e not in ("f64", "json") for e in encodings):
        parser.error(f"--encodings takes f64 and/or json, got {args.encodings!r}")
    os.environ.setdefault("PYTHONUNBUFFERED", "1")
    config = MatchConfig(half_time=args.half_time, seed=args.seed)
    in_process(MatchConfig(half_time=10, kick_off_wait=5))  # compile the kernels before timing
    gc.collect()
    gc.freeze()
    local = []
    net: dict = {e: [] for e in encodings}
    ratios: dict = {e: [] for e in encodings}
    totals = {e: {"step": 0.0, "wait": 0.0, "seconds": 0.0, "cycles": 0} for e in encodings}
    for _ in range(args.repeats):
        rate, score, cycles = in_process(config)
        local.append(rate)
        for encoding in encodings:
            net_rate, net_score, net_cycles, split = served(config, encoding)
            if (net_score, net_cycles) != (score, cycles):
                raise SystemExit(
                    f"the served match ({encoding}) ended {net_score} after {net_cycles}, in-process {score} "
                    f"after {cycles}"
                )
            net[encoding].append(net_rate)
            ratios[encoding].append(net_rate / rate)
            for key in ("step", "wait", "seconds"):
                totals[encoding][key] += split[key]
            totals[encoding]["cycles"] += net_cycles
    print(f"full match: formation v formation, 11 v 11, half_time {args.half_time}, {cycles} cycles, score {score}")
    print(spread("inprocess_full_match_cycles_per_s", local))
    for encoding in encodings:
        tag = f"_{encoding}" if len(encodings) > 1 else ""
        print(spread(f"net_full_match_cycles_per_s{tag}", net[encoding]))
        print(spread(f"net_full_match_ratio{tag}", ratios[encoding], 3))
        total = totals[encoding]
        per = 1e3 / total["cycles"]
        other = total["seconds"] - total["step"] - total["wait"]
        print(
            f"net_full_match_split_per_cycle{tag}: step {total['step'] * per:.3f} ms, waiting for the teams "
            f"{total['wait'] * per:.3f} ms, the server's rest {other * per:.3f} ms"
        )


if __name__ == "__main__":
    main()
