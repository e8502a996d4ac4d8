"""Network speed of the match server: HFO in sync mode with every seat remote, each team's agent a
``touchline play`` process, against the same trials played in-process by ``run_trials``.

    python bench/net_speed.py [--trials 30] [--trials-4v4 10] [--repeats 3] [--rounds 5000] [--only NAME,...]

Each repeat runs every variant once, back to back (so a busy spell of the machine hits all of them),
and checks that every networked run played the in-process run's cycles. Prints ``name value``
lines, medians over the repeats: ``inprocess_1v1_cycles_per_s``; ``net_1v1_cycles_per_s`` (the
defaults: inline decisions, ``f64`` observations, TCP on loopback); ``net_1v1_queued``,
``net_1v1_base64`` and ``net_1v1_unixsock`` (the same with ``--queued``, with
``--observation-encoding f64-base64``, over a ``unixsock-stream`` endpoint) and the default's
ratio to each, per repeat then the median; action_rtt_p50_us and action_rtt_p99_us (from the
server publishing an observation to the agent's action arriving; it includes the agent's decision
time); the server's own per-cycle overhead (everything in the main loop but waiting for agents and
stepping the game) and its process's CPU time per cycle; ``inprocess_4v4`` and
``net_4v4_cycles_per_s`` (teacher x4 against goalie + defender x3, one team client per team:
``--policy`` once per seat, each team's seats in one bundle), ``net_4v4_unbundled`` (the same team
clients with ``--no-bundle``: every seat on its own keys) and ``net_4v4_seat_processes`` (one
process per seat); ``net_1v1_stock_runtime`` and ``pingpong_2peers_stock_runtime``: the same runs
in a child process on zenoh's stock thread pools (``ZENOH_RUNTIME="()"``, inherited by its agents)
instead of the fewer pools that ``sim.server.options.ZENOH_RUNTIME`` asks for; ``net_1v1_express``:
the match with zenoh's express messages on every per-cycle publisher (``TOUCHLINE_ZENOH_EXPRESS=1``).

The transport's own limit, measured the same way in each repeat: a bare zenoh ping-pong with the
server's structure and nothing else (the pinging process publishes a message the size of an
observation with declared express publishers and waits on a ``threading.Event`` that the reply
callbacks set; each ponging process, a separate process opened like an agent, answers with a
message the size of an action from inside its subscriber callback):
zenoh_pingpong_1peer_rounds_per_s / _rtt_p50_us with one ponging process,
zenoh_pingpong_2peers_rounds_per_s with two (every round waits for both, as a 1v1 cycle waits for
both agents), and the same over a Unix socket. Every callback runs in zenoh's receiving thread, as
the server's and the client's do (``zenoh.handlers.Callback(..., indirect=False)``);
``pingpong_2peers_indirect`` is the same with zenoh-python's default, a hand-off to a Python thread
per message. The networked match cannot beat the direct round rate: what it adds per cycle is the
game step and the Python on both ends.

    python bench/net_speed.py --attacks [KIND,...] [--repeats 3]

measures the victim's side of docs/PROTOCOL.md's safety: the same 1v1 match (both agents remote,
each a ``touchline play`` process) while an attacker process, a stranger on the same zenoh network,
runs one attack; the figure is the match's cycles/s during the attack over its cycles/s in the
quiet second before the attacker started, in the same run (so a busy spell of the machine hits both), median over
the repeats, the attacks interleaved: ``attack_<name>_rate_ratio`` for

- ``flood_victim``: 20,000 unsigned or wrongly signed actions on seat 0's action key, as fast as
  the attacker can send them; ``flood_unused``: the same on a key nobody subscribes to (what the
  attacker's own traffic costs the machine);
- ``huge_joins``: five 10 MB join requests;
- ``forged_per_cycle``: for every observation of seat 0, a forged action and a fake observation;
  ``per_cycle_unused``: the same two messages on a key nobody subscribes to (the attacker woken
  every cycle: what that alone costs on the machine);
- ``replay``: every action of seat 0 sent again, signature and all;
- ``squat``: a join every 10 ms, never followed by a liveliness token.

The goal is 0.9 for each; on a 2-core machine the attacker's own process takes CPU from the match,
which ``flood_unused`` shows.
"""

from __future__ import annotations

import argparse
import gc
import itertools
import json
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import zenoh

import teachers
from sim.hfo import HFOConfig, run_trials
from sim.server import PROTOCOL_VERSION, Keys, MatchServer, ServeOptions, zenoh_config

ROOT = Path(__file__).resolve().parents[1]


def free_endpoint() -> str:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{probe.getsockname()[1]}"


def in_process(config: HFOConfig) -> tuple[float, int]:
    started = time.perf_counter()
    offense, defense = team_policies(config)
    records = run_trials(config, [teachers.make(name) for name in offense + defense])
    return sum(r.cycles for r in records) / (time.perf_counter() - started), sum(r.cycles for r in records)


def unix_endpoint() -> str:
    """A fresh Unix-socket endpoint (zenoh's ``unixsock-stream``) in the temporary directory."""
    return f"unixsock-stream/{tempfile.gettempdir()}/touchline-bench-{os.getpid()}-{next(_SOCKETS)}.sock"


_SOCKETS = itertools.count()


def team_policies(config: HFOConfig, offense: str = "teacher") -> tuple[list[str], list[str]]:
    """The policy specs of each team: ``offense`` on every offense seat, the goalie and defenders."""
    return [offense] * config.offense, (["goalie"] + ["defender"] * (config.defense - 1))[: config.defense]


def networked(
    config: HFOConfig,
    agent_args: tuple[str, ...] = (),
    offense: str = "teacher",
    *,
    endpoint: str | None = None,
    team_clients: bool = True,
) -> dict:
    """The trials of ``config`` served, ``offense`` (a policy spec or checkpoint) on every offense
    seat and the goalie (then defenders) on the defense, with ``touchline play`` processes: one per
    team (a team client, ``--policy`` once per seat) or, with ``team_clients=False``, one per seat.
    Returns the rate, the per-cycle timings, the server process's CPU time per cycle and the records."""
    endpoint = endpoint or free_endpoint()
    options = ServeOptions(listen=(endpoint,), deadline_ms=10_000)
    offense_specs, defense_specs = team_policies(config, offense)
    groups = []
    for team, specs in (("offense", offense_specs), ("defense", defense_specs)):
        if not specs:
            continue
        roles = ["--role", "goalie"] if team == "defense" else []
        if team_clients:
            groups.append([arg for spec in specs for arg in ("--policy", spec)] + ["--team", team, *roles])
        else:
            field = ["--role", "player"] if team == "defense" else []  # the goalie's seat is the goalie's
            groups += [
                ["--policy", spec, "--team", team, *(roles if n == 0 else field)] for n, spec in enumerate(specs)
            ]
    agents = []
    with MatchServer(config, [None] * config.num_players, options=options, timing=True) as server:
        for group in groups:
            agents.append(
                subprocess.Popen(
                    [sys.executable, "-m", "league.cli", "play", *group, "--connect", endpoint, *agent_args],
                    cwd=ROOT,
                    stdout=subprocess.DEVNULL,
                    env=dict(os.environ, PYTHONUNBUFFERED="1"),
                )
            )
        try:
            if not server.wait_for_seats(timeout=300):
                raise RuntimeError("the agents did not join")
            cpu = time.process_time()
            started = time.perf_counter()
            records = server.run()
            elapsed = time.perf_counter() - started
            cpu = time.process_time() - cpu
        finally:
            for agent in agents:
                agent.wait(30)
    cycles = sum(r.cycles for r in records)
    timing = server.timing
    rtt = np.array(timing["action_rtt"]) * 1e6
    overhead = (elapsed - timing["wait"] - timing["step"]) / max(1, timing["cycles"])
    return {
        "rate": cycles / elapsed,
        "cycles": cycles,
        "rtt_p50": float(np.percentile(rtt, 50)),
        "rtt_p99": float(np.percentile(rtt, 99)),
        "overhead_us": overhead * 1e6,
        "step_us": timing["step"] / max(1, timing["cycles"]) * 1e6,
        "server_cpu_us": cpu / max(1, cycles) * 1e6,
        "records": records,
    }


# -- the bare transport -----------------------------------------------------------------------------
PING_BYTES, PONG_BYTES = 810, 110  # a 1v1 observation message (f64-base64) and an action message


def pong(endpoint: str, index: int, direct: bool = True) -> None:
    """A ponging process: answer every ping from inside the subscriber callback, until "end";
    ``direct``: the callback runs in zenoh's receiving thread, as the client's (else in zenoh-python's
    Python thread, its default)."""
    with zenoh.open(zenoh_config(connect=[endpoint])) as session:
        publisher = session.declare_publisher(f"bench/pong/{index}", express=True)
        done = threading.Event()
        answer = b"a" * PONG_BYTES

        def on_ping(sample: zenoh.Sample) -> None:
            if len(sample.payload) < PING_BYTES:
                done.set()
            else:
                publisher.put(answer)

        subscriber = session.declare_subscriber(f"bench/ping/{index}", handler(on_ping, direct))
        token = session.liveliness().declare_token(f"bench/alive/{index}")  # after the subscriber: ready
        done.wait()
        token.undeclare()
        subscriber.undeclare()


def handler(callback, direct: bool):
    """A subscriber's callback, run in zenoh's receiving thread (``direct``, as the server and the
    client run theirs) or in zenoh-python's own Python thread (its default)."""
    return zenoh.handlers.Callback(callback, indirect=not direct)


def pingpong(peers: int, rounds: int, endpoint: str | None = None, direct: bool = True) -> dict:
    """``rounds`` rounds of one ping to each of ``peers`` ponging processes, each round waiting for
    every answer; the first tenth is warm-up. ``direct``: every callback runs in zenoh's receiving
    thread, as the match's do (else zenoh-python's default, a hand-off to a Python thread)."""
    endpoint = endpoint or free_endpoint()
    with zenoh.open(zenoh_config(listen=[endpoint])) as session:
        ready = threading.Semaphore(0)
        alive = session.liveliness().declare_subscriber(
            "bench/alive/*",
            lambda sample: ready.release() if sample.kind == zenoh.SampleKind.PUT else None,
            history=True,
        )
        publishers = [
            session.declare_publisher(f"bench/ping/{i}", express=True, congestion_control=zenoh.CongestionControl.BLOCK)
            for i in range(peers)
        ]
        lock, answered = threading.Lock(), threading.Event()
        awaited = [0]

        def on_pong(sample: zenoh.Sample) -> None:
            with lock:
                awaited[0] -= 1
                if awaited[0] == 0:
                    answered.set()

        subscribers = [session.declare_subscriber(f"bench/pong/{i}", handler(on_pong, direct)) for i in range(peers)]
        processes = [
            subprocess.Popen([sys.executable, __file__, "--pong", endpoint, str(i), str(int(direct))], cwd=ROOT)
            for i in range(peers)
        ]
        try:
            for _ in range(peers):
                if not ready.acquire(timeout=60):
                    raise RuntimeError("a ponging process did not come up")
            ping = b"p" * PING_BYTES
            rtts = np.empty(rounds)
            warm = rounds // 10
            for k in range(rounds):
                if k == warm:
                    started = time.perf_counter()
                answered.clear()
                with lock:
                    awaited[0] = peers
                sent = time.perf_counter()
                for publisher in publishers:
                    publisher.put(ping)
                if not answered.wait(5):
                    raise RuntimeError("a pong got lost")
                rtts[k] = time.perf_counter() - sent
            elapsed = time.perf_counter() - started
        finally:
            for publisher in publishers:
                publisher.put(b"end")
            for process in processes:
                process.wait(30)
        for entity in subscribers + publishers + [alive]:
            entity.undeclare()
    rtts = rtts[warm:] * 1e6
    return {
        "rate": (rounds - warm) / elapsed,
        "p50": float(np.percentile(rtts, 50)),
        "p99": float(np.percentile(rtts, 99)),
    }


# -- attacks ---------------------------------------------------------------------------------------
ATTACKS = ("flood_victim", "flood_unused", "huge_joins", "forged_per_cycle", "per_cycle_unused", "replay", "squat")
ATTACK_S = 2.0  # how long the sustained attacks last


def attack(kind: str, endpoint: str) -> None:
    """An attacker process: prints ``start T`` and ``end T`` (``time.monotonic``, one clock for the
    whole machine) around one attack on seat 0 of the default match."""
    keys = Keys("touchline", "match")
    with zenoh.open(zenoh_config(connect=[endpoint])) as session:
        block = {"congestion_control": zenoh.CongestionControl.BLOCK}
        victim = session.declare_publisher(keys.action(0), **block)
        unused = session.declare_publisher(f"{keys.base}/seat/99/act", **block)
        fake_obs = session.declare_publisher(keys.observation(0))
        junk = json.dumps({"trial": 0, "cycle": 0, "action": [3, 100.0, 0.0]}).encode()
        time.sleep(0.5)  # declarations known to the server
        print(f"start {time.monotonic()}", flush=True)
        if kind in ("flood_victim", "flood_unused"):
            publisher = victim if kind == "flood_victim" else unused
            for count in range(20_000):
                publisher.put(junk, attachment=b"x" * 32 if count % 2 else None)
        elif kind == "huge_joins":
            huge = json.dumps({"protocol": PROTOCOL_VERSION, "join_id": "huge-join-1", "name": "x" * 10_000_000})
            for _ in range(5):
                list(session.get(keys.join, payload=huge, timeout=10.0))
        elif kind in ("forged_per_cycle", "per_cycle_unused", "replay"):
            key = keys.action(0) if kind == "replay" else keys.observation(0)

            replayed: set[bytes] = set()

            def on_sample(sample: zenoh.Sample) -> None:
                # the session's own puts come back to its subscriber: answer the server's and the agent's only
                mac = sample.attachment.to_bytes() if sample.attachment is not None else b"x" * 32
                if mac == b"x" * 32 or mac in replayed:
                    return
                try:
                    if kind == "replay":
                        replayed.add(mac)
                        victim.put(sample.payload.to_bytes(), attachment=mac)
                    elif kind == "per_cycle_unused":
                        unused.put(junk, attachment=b"x" * 32)
                        unused.put(b'{"type":"obs","seq":999999999,"trial":0,"cycle":0,"status":"IN_GAME"}')
                    else:
                        victim.put(junk, attachment=b"x" * 32)
                        fake_obs.put(b'{"type":"obs","seq":999999999,"trial":0,"cycle":0,"status":"IN_GAME"}')
                except zenoh.ZError:  # the session closing under a late sample
                    pass

            subscriber = session.declare_subscriber(key, on_sample)
            time.sleep(ATTACK_S)
            subscriber.undeclare()
        elif kind == "squat":
            end = time.monotonic() + ATTACK_S
            count = 0
            while time.monotonic() < end:
                request = {"protocol": PROTOCOL_VERSION, "join_id": f"squat-{count:08d}"}
                list(session.get(keys.join, payload=json.dumps(request), timeout=2.0))
                count += 1
                time.sleep(0.01)
        print(f"end {time.monotonic()}", flush=True)


def _play(endpoint: str, policy: str, team: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "league.cli", "play", "--policy", policy, "--team", team, "--connect", endpoint],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        env=dict(os.environ, PYTHONUNBUFFERED="1"),
    )


def attacked(kind: str) -> float:
    """One run: the victim's cycles/s during ``kind`` over its cycles/s in the quiet second before."""
    endpoint = free_endpoint()
    config = HFOConfig(trials=1_000_000, seed=3, frames_per_trial=500)
    times: list[float] = []
    options = ServeOptions(listen=(endpoint,), deadline_ms=10_000)
    with MatchServer(
        config, [None, None], options=options, sink=lambda record: times.append(time.monotonic())
    ) as server:
        agents = [_play(endpoint, "teacher", "offense"), _play(endpoint, "goalie", "defense")]
        runner = threading.Thread(target=server.run, daemon=True)
        try:
            if not server.wait_for_seats(timeout=60):
                raise RuntimeError("the agents did not join")
            runner.start()
            while len(times) < 500:  # warm: the agents' first decisions are behind them
                time.sleep(0.05)
            launched = time.monotonic()
            attacker = subprocess.Popen(
                [sys.executable, __file__, "--attack", kind, endpoint], cwd=ROOT, stdout=subprocess.PIPE, text=True
            )
            started = float(attacker.stdout.readline().split()[1])
            ended = float(attacker.stdout.readline().split()[1])
            attacker.wait(30)
            ended = max(ended, started + 0.25)  # a burst sent faster than that: the quarter second it lands in
            time.sleep(max(0.0, ended - time.monotonic()) + 0.05)
        finally:
            server.stop("benchmark over")
            runner.join(30)
            for agent in agents:
                agent.wait(30)

    def rate(low: float, high: float) -> float:
        return sum(low <= t < high for t in times) / (high - low)

    quiet = rate(launched - 1.0, launched)  # the second before the attacker process existed
    return rate(started, ended) / quiet if quiet else float("nan")


def attacks(repeats: int, kinds: tuple[str, ...] = ATTACKS) -> None:
    ratios: dict[str, list[float]] = {kind: [] for kind in kinds}
    for _ in range(repeats):
        for kind in kinds:  # interleaved: a busy spell of the machine hits every attack
            ratios[kind].append(attacked(kind))
    print(f"# HFO 1v1 teacher v goalie, both remote; {repeats} repeats, {os.cpu_count()} CPUs")
    for kind, values in ratios.items():
        measured = [v for v in values if v == v] or [float("nan")]  # nan: the match stood still before it
        print(f"attack_{kind}_rate_ratio {statistics.median(measured):.2f}")
    for kind, values in ratios.items():
        print(f"# {kind} per repeat: {' '.join(f'{v:.2f}' for v in values)}")
    print(f"# load average during the run: {os.getloadavg()[0]:.1f} (other work on the machine skews all figures)")


STOCK_RUNTIME = {"ZENOH_RUNTIME": "()"}  #: zenoh's stock thread pools, not sim.server.options.ZENOH_RUNTIME's


def variants(args, config: HFOConfig, config4: HFOConfig) -> dict:
    """name -> what one repeat runs; interleaved, so that a busy spell of the machine hits all of them."""
    return {
        "inprocess_1v1": lambda: in_process(config),
        "net_1v1": lambda: networked(config),
        "net_1v1_queued": lambda: networked(config, ("--queued",)),
        "net_1v1_base64": lambda: networked(config, ("--observation-encoding", "f64-base64")),
        "net_1v1_unixsock": lambda: networked(config, endpoint=unix_endpoint()),
        "pingpong_1peer": lambda: pingpong(1, args.rounds),
        "pingpong_2peers": lambda: pingpong(2, args.rounds),
        "pingpong_2peers_indirect": lambda: pingpong(2, args.rounds, direct=False),
        "pingpong_2peers_unixsock": lambda: pingpong(2, args.rounds, unix_endpoint()),
        "inprocess_4v4": lambda: in_process(config4),
        "net_4v4": lambda: networked(config4),
        "net_4v4_unbundled": lambda: networked(config4, ("--no-bundle",)),
        "net_4v4_seat_processes": lambda: networked(config4, team_clients=False),
    }


def in_child(name: str, args, env: dict) -> dict:
    """Run ``name`` in a fresh process (its agents inherit its environment) with ``env`` on top of
    this one's."""
    command = [sys.executable, __file__, "--one", name, "--trials", str(args.trials), "--seed", str(args.seed)]
    command += ["--rounds", str(args.rounds), "--trials-4v4", str(args.trials_4v4)]
    done = subprocess.run(command, cwd=ROOT, env=dict(os.environ, **env), capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=30)
    parser.add_argument("--trials-4v4", type=int, default=10, help="trials of the 4v4 match")
    parser.add_argument(
        "--only", metavar="NAME,...", help="only these runs (and the in-process ones), e.g. net_1v1,net_1v1_queued"
    )
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--rounds", type=int, default=5000, help="ping-pong rounds per repeat")
    parser.add_argument("--pong", nargs=3, metavar=("ENDPOINT", "INDEX", "DIRECT"), help=argparse.SUPPRESS)
    parser.add_argument(
        "--attacks",
        nargs="?",
        const=",".join(ATTACKS),
        metavar="KIND,...",
        help=f"the victim's cycles/s under each attack (default all: {', '.join(ATTACKS)})",
    )
    parser.add_argument("--attack", nargs=2, metavar=("KIND", "ENDPOINT"), help=argparse.SUPPRESS)
    parser.add_argument("--one", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.pong:
        pong(args.pong[0], int(args.pong[1]), args.pong[2] == "1")
        return
    if args.attack:
        attack(*args.attack)
        return
    if args.attacks:
        kinds = tuple(args.attacks.split(","))
        unknown = set(kinds) - set(ATTACKS)
        if unknown:
            parser.error(f"unknown attack(s) {sorted(unknown)}; known: {', '.join(ATTACKS)}")
        attacks(args.repeats, kinds)
        return
    config = HFOConfig(trials=args.trials, seed=args.seed)
    config4 = HFOConfig(offense=4, defense=4, trials=args.trials_4v4, seed=args.seed)
    runs = variants(args, config, config4)
    if args.one:  # a child of in_child: one run, its figures as JSON on stdout
        result = runs[args.one]()
        print(json.dumps({k: v for k, v in result.items() if k != "records"}))
        return
    for warm in (config, config4):  # compile, warm caches
        in_process(warm.replace(trials=2))
    gc.collect()
    gc.freeze()  # as `touchline serve` and `touchline play` do; the in-process runs get it too
    runs.update(
        {  # the same runs in a process of zenoh's stock runtimes (and its agents, which inherit them)
            "net_1v1_stock_runtime": lambda: in_child("net_1v1", args, STOCK_RUNTIME),
            "pingpong_2peers_stock_runtime": lambda: in_child("pingpong_2peers", args, STOCK_RUNTIME),
            # every per-cycle publisher express (sim.server.protocol.EXPRESS), server and agents alike
            "net_1v1_express": lambda: in_child("net_1v1", args, {"TOUCHLINE_ZENOH_EXPRESS": "1"}),
        }
    )
    if args.only:
        unknown = set(args.only.split(",")) - set(runs)
        if unknown:
            parser.error(f"unknown run(s) {sorted(unknown)}; known: {', '.join(runs)}")
        runs = {name: run for name, run in runs.items() if name in args.only.split(",") or name.startswith("inprocess")}
    got: dict[str, list] = {name: [] for name in runs}
    for _ in range(args.repeats):
        for name, run in runs.items():
            got[name].append(run())
    for name, values in got.items():  # every networked run played the in-process run's cycles
        if name.startswith("net_"):
            local = got["inprocess_4v4" if "4v4" in name else "inprocess_1v1"]
            assert all(n["cycles"] == local[0][1] for n in values), f"{name} played different cycles"
    median = statistics.median

    def rate(name: str) -> float:
        if name.startswith("inprocess"):
            return median(r for r, _ in got[name])
        return median(n["rate"] for n in got[name])

    print(
        f"# HFO 1v1 teacher v goalie, {args.trials} trials ({got['inprocess_1v1'][0][1]} cycles); 4v4 teacher x4 v "
        f"goalie + defender x3, {args.trials_4v4} trials; seed {args.seed}, {args.repeats} repeats, "
        f"{os.cpu_count()} CPUs"
    )
    lines = []
    for name in runs:
        if name.startswith(("net_", "inprocess")):
            lines.append((f"{name}_cycles_per_s", f"{rate(name):.0f}"))
        else:
            lines.append((f"zenoh_{name}_rounds_per_s", f"{rate(name):.0f}"))
            lines.append((f"zenoh_{name}_rtt_p50_us", f"{median(b['p50'] for b in got[name]):.0f}"))
    if "net_1v1" in got:
        net = got["net_1v1"]
        lines += [
            ("net_to_inprocess_ratio", f"{rate('net_1v1') / rate('inprocess_1v1'):.2f}"),
            ("action_rtt_p50_us", f"{median(n['rtt_p50'] for n in net):.0f}"),
            ("action_rtt_p99_us", f"{median(n['rtt_p99'] for n in net):.0f}"),
            ("server_overhead_per_cycle_us", f"{median(n['overhead_us'] for n in net):.0f}"),
            ("server_step_per_cycle_us", f"{median(n['step_us'] for n in net):.0f}"),
            ("server_cpu_per_cycle_us", f"{median(n['server_cpu_us'] for n in net):.0f}"),
        ]
        others = ("net_1v1_queued", "net_1v1_base64", "net_1v1_unixsock", "net_1v1_stock_runtime", "net_1v1_express")
        for other in others:
            if other in got:  # per repeat, then the median: both runs of a repeat share the machine's state
                ratios = [n["rate"] / o["rate"] for n, o in zip(net, got[other], strict=True)]
                lines.append((f"net_1v1_to_{other[8:]}_ratio", f"{median(ratios):.2f}"))
        for ceiling in ("pingpong_2peers", "pingpong_2peers_indirect"):
            if ceiling in got:
                ratios = [n["rate"] / b["rate"] for n, b in zip(net, got[ceiling], strict=True)]
                lines.append((f"net_to_{ceiling}_ratio", f"{median(ratios):.2f}"))
    for label, top, bottom in (
        ("net_to_pingpong_2peers_ratio_stock_runtime", "net_1v1_stock_runtime", "pingpong_2peers_stock_runtime"),
        ("pingpong_2peers_to_stock_runtime_ratio", "pingpong_2peers", "pingpong_2peers_stock_runtime"),
    ):
        if top in got and bottom in got:
            ratios = [n["rate"] / b["rate"] for n, b in zip(got[top], got[bottom], strict=True)]
            lines.append((label, f"{median(ratios):.2f}"))
    for other in ("net_4v4_unbundled", "net_4v4_seat_processes"):
        if "net_4v4" in got and other in got:
            ratios = [t["rate"] / o["rate"] for t, o in zip(got["net_4v4"], got[other], strict=True)]
            lines.append((f"net_4v4_to_{other[8:]}_ratio", f"{median(ratios):.2f}"))
    for key, value in lines:
        print(f"{key} {value}")
    for name, values in got.items():
        figures = [v[0] if name.startswith("inprocess") else v["rate"] for v in values]
        print(f"# {name} per repeat: {' '.join(f'{f:.0f}' for f in figures)}")
    print(f"# load average during the run: {os.getloadavg()[0]:.1f} (other work on the machine skews all figures)")


if __name__ == "__main__":
    main()
