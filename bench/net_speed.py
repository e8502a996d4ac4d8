"""Network speed of the match server: HFO 1v1 in sync mode with both players remote, each agent in
its own process (``touchline play``), against the same trials played in-process by ``run_trials``.

    python bench/net_speed.py [--trials 30] [--repeats 3]

Prints ``name value`` lines: net_1v1_cycles_per_s, inprocess_1v1_cycles_per_s (same run, same
trials and seed, so both play exactly the same cycles), their ratio, action_rtt_p50_us and
action_rtt_p99_us (from the server publishing an observation to the agent's action arriving; it
includes the agent's decision time), and the server's own per-cycle overhead (everything in the
main loop but waiting for agents and stepping the game). Figures are medians over the repeats.
"""

from __future__ import annotations

import argparse
import os
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import teachers
from sim.hfo import HFOConfig, run_trials
from sim.server import MatchServer, ServeOptions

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
            agents.append(subprocess.Popen(
                [sys.executable, "-m", "league.cli", "play", "--policy", policy, "--team", team, "--connect", endpoint],
                cwd=ROOT, stdout=subprocess.DEVNULL, env=dict(os.environ, PYTHONUNBUFFERED="1")))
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
    return {"rate": cycles / elapsed, "cycles": cycles, "rtt_p50": float(np.percentile(rtt, 50)),
            "rtt_p99": float(np.percentile(rtt, 99)), "overhead_us": overhead * 1e6,
            "step_us": timing["step"] / max(1, timing["cycles"]) * 1e6}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=30)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    config = HFOConfig(trials=args.trials, seed=args.seed)
    run_trials(config.replace(trials=2), [teachers.make("teacher"), teachers.make("goalie")])  # compile, warm caches
    net, local = [], []
    for _ in range(args.repeats):
        local.append(in_process(config))
        net.append(networked(config))
        assert net[-1]["cycles"] == local[-1][1], "the network run played different cycles"
    median = statistics.median
    net_rate, local_rate = median(n["rate"] for n in net), median(rate for rate, _ in local)
    print(f"# HFO 1v1 teacher v goalie, {args.trials} trials ({local[0][1]} cycles), seed {args.seed}, "
          f"{args.repeats} repeats, {os.cpu_count()} CPUs")
    print(f"net_1v1_cycles_per_s {net_rate:.0f}")
    print(f"inprocess_1v1_cycles_per_s {local_rate:.0f}")
    print(f"net_to_inprocess_ratio {net_rate / local_rate:.2f}")
    print(f"action_rtt_p50_us {median(n['rtt_p50'] for n in net):.0f}")
    print(f"action_rtt_p99_us {median(n['rtt_p99'] for n in net):.0f}")
    print(f"server_overhead_per_cycle_us {median(n['overhead_us'] for n in net):.0f}")
    print(f"server_step_per_cycle_us {median(n['step_us'] for n in net):.0f}")
    print("# per repeat net/inprocess cycles/s: " + ", ".join(
        f"{n['rate']:.0f}/{rate:.0f}" for n, (rate, _) in zip(net, local, strict=True)))


if __name__ == "__main__":
    main()
