"""Network speed of the match server: HFO 1v1 in sync mode with both players remote, each agent in
its own process (``touchline play``), against the same trials played in-process by ``run_trials``.

    python bench/net_speed.py [--trials 30] [--repeats 3] [--rounds 5000]

Prints ``name value`` lines: net_1v1_cycles_per_s, inprocess_1v1_cycles_per_s (same run, same
trials and seed, so both play exactly the same cycles), their ratio, action_rtt_p50_us and
action_rtt_p99_us (from the server publishing an observation to the agent's action arriving; it
includes the agent's decision time), and the server's own per-cycle overhead (everything in the
main loop but waiting for agents and stepping the game). Figures are medians over the repeats.

The transport's own limit, measured the same way in each repeat: a bare zenoh ping-pong with the
server's structure and nothing else (the pinging process publishes a message the size of an
observation with declared express publishers and waits on a ``threading.Event`` that the reply
callbacks set; each ponging process, a separate process opened like an agent, answers with a
message the size of an action from inside its subscriber callback):
zenoh_pingpong_rtt_p50_us / _p99_us with one ponging process, and zenoh_pingpong_2peers_rounds_per_s
with two (every round waits for both, as a 1v1 cycle waits for both agents). The networked match
cannot beat that round rate: what it adds per cycle is the game step and the Python on both ends.
"""

from __future__ import annotations

import argparse
import gc
import os
import socket
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import zenoh

import teachers
from sim.hfo import HFOConfig, run_trials
from sim.server import MatchServer, ServeOptions, zenoh_config

ROOT = Path(__file__).resolve().parents[1]


def free_endpoint() -> str:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{probe.getsockname()[1]}"


def in_process(config: HFOConfig) -> tuple[float, int]:
    started = time.perf_counter()
    records = run_trials(config, [teachers.make("teacher"), teachers.make("goalie")])
    return sum(r.cycles for r in records) / (time.perf_counter() - started), sum(r.cycles for r in records)


def networked(config: HFOConfig) -> dict:
    endpoint = free_endpoint()
    options = ServeOptions(listen=(endpoint,), deadline_ms=10_000)
    agents = []
    with MatchServer(config, [None, None], options=options, timing=True) as server:
        for policy, team in (("teacher", "offense"), ("goalie", "defense")):
            agents.append(
                subprocess.Popen(
                    [
                        sys.executable,
                        "-m",
                        "league.cli",
                        "play",
                        "--policy",
                        policy,
                        "--team",
                        team,
                        "--connect",
                        endpoint,
                    ],
                    cwd=ROOT,
                    stdout=subprocess.DEVNULL,
                    env=dict(os.environ, PYTHONUNBUFFERED="1"),
                )
            )
        try:
            if not server.wait_for_seats(timeout=60):
                raise RuntimeError("the agents did not join")
            started = time.perf_counter()
            records = server.run()
            elapsed = time.perf_counter() - started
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
    }


# -- the bare transport -----------------------------------------------------------------------------
PING_BYTES, PONG_BYTES = 810, 110  # a 1v1 observation message (f64-base64) and an action message


def pong(endpoint: str, index: int) -> None:
    """A ponging process: answer every ping from inside the subscriber callback, until "end"."""
    with zenoh.open(zenoh_config(connect=[endpoint])) as session:
        publisher = session.declare_publisher(f"bench/pong/{index}", express=True)
        done = threading.Event()
        answer = b"a" * PONG_BYTES

        def on_ping(sample: zenoh.Sample) -> None:
            if len(sample.payload) < PING_BYTES:
                done.set()
            else:
                publisher.put(answer)

        subscriber = session.declare_subscriber(f"bench/ping/{index}", on_ping)
        token = session.liveliness().declare_token(f"bench/alive/{index}")  # after the subscriber: ready
        done.wait()
        token.undeclare()
        subscriber.undeclare()


def pingpong(peers: int, rounds: int) -> dict:
    """``rounds`` rounds of one ping to each of ``peers`` ponging processes, each round waiting for
    every answer; the first tenth is warm-up."""
    endpoint = free_endpoint()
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

        subscribers = [session.declare_subscriber(f"bench/pong/{i}", on_pong) for i in range(peers)]
        processes = [
            subprocess.Popen([sys.executable, __file__, "--pong", endpoint, str(i)], cwd=ROOT) for i in range(peers)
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=30)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--rounds", type=int, default=5000, help="ping-pong rounds per repeat")
    parser.add_argument("--pong", nargs=2, metavar=("ENDPOINT", "INDEX"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.pong:
        pong(args.pong[0], int(args.pong[1]))
        return
    config = HFOConfig(trials=args.trials, seed=args.seed)
    run_trials(config.replace(trials=2), [teachers.make("teacher"), teachers.make("goalie")])  # compile, warm caches
    gc.collect()
    gc.freeze()  # as `touchline serve` and `touchline play` do; the in-process runs get it too
    net, local, bare, bare2 = [], [], [], []
    for _ in range(args.repeats):  # interleaved, so that a busy spell of the machine hits all of them
        local.append(in_process(config))
        net.append(networked(config))
        assert net[-1]["cycles"] == local[-1][1], "the network run played different cycles"
        bare.append(pingpong(1, args.rounds))
        bare2.append(pingpong(2, args.rounds))
    median = statistics.median
    net_rate, local_rate = median(n["rate"] for n in net), median(rate for rate, _ in local)
    print(
        f"# HFO 1v1 teacher v goalie, {args.trials} trials ({local[0][1]} cycles), seed {args.seed}, "
        f"{args.repeats} repeats, {os.cpu_count()} CPUs"
    )
    print(f"net_1v1_cycles_per_s {net_rate:.0f}")
    print(f"inprocess_1v1_cycles_per_s {local_rate:.0f}")
    print(f"net_to_inprocess_ratio {net_rate / local_rate:.2f}")
    print(f"action_rtt_p50_us {median(n['rtt_p50'] for n in net):.0f}")
    print(f"action_rtt_p99_us {median(n['rtt_p99'] for n in net):.0f}")
    print(f"server_overhead_per_cycle_us {median(n['overhead_us'] for n in net):.0f}")
    print(f"server_step_per_cycle_us {median(n['step_us'] for n in net):.0f}")
    print(f"zenoh_pingpong_rtt_p50_us {median(b['p50'] for b in bare):.0f}")
    print(f"zenoh_pingpong_rtt_p99_us {median(b['p99'] for b in bare):.0f}")
    print(f"zenoh_pingpong_2peers_rtt_p50_us {median(b['p50'] for b in bare2):.0f}")
    print(f"zenoh_pingpong_2peers_rounds_per_s {median(b['rate'] for b in bare2):.0f}")
    print(f"net_to_pingpong_2peers_ratio {net_rate / median(b['rate'] for b in bare2):.2f}")
    print(
        "# per repeat net/inprocess cycles/s: "
        + ", ".join(f"{n['rate']:.0f}/{rate:.0f}" for n, (rate, _) in zip(net, local, strict=True))
    )
    print(
        "# per repeat ping-pong rounds/s, 1 peer/2 peers: "
        + ", ".join(f"{b['rate']:.0f}/{b2['rate']:.0f}" for b, b2 in zip(bare, bare2, strict=True))
    )
    print(f"# load average during the run: {os.getloadavg()[0]:.1f} (other work on the machine skews all figures)")


if __name__ == "__main__":
    main()
