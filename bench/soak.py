"""Memory soak: the resident set size (RSS) of a process playing many HFO trials, in-process and served.

Two runs, each after a warm-up (imports, compiled kernels, caches) that is not counted:

- ``in-process``: one ``sim.trial.TrialLoop`` plays trial after trial with the teacher and the goalie;
- ``served``: an in-process ``MatchServer`` (zenoh) whose offense seat is played by a
  ``touchline play`` client process over the loopback, the goalie in the server.

Each prints the RSS after the warm-up and at the end, the growth in percent, the least-squares slope
in bytes per trial over the samples, and the growth that slope gives over ``--target`` trials
(100,000 by default), so that a shorter run is extrapolated plainly. The served run samples the
client process's RSS the same way, and fails on either process's growth. ``--collect`` runs a full
garbage collection before each sample of this process (not the client's), which separates what it
holds from garbage waiting for the collector. Short trials (``--frames-per-trial``) play more
trials a second: the per-trial work (placement, policy resets, the trial's record) is
what a leak would come from.

    python bench/soak.py --trials 100000 --frames-per-trial 20 --served-trials 2000
    python bench/soak.py --served-trials 0            # in-process only
    PYTHONPATH=OLD_CHECKOUT python bench/soak.py ...  # the same against another checkout

Exit status 1 when a run's growth, measured or extrapolated to ``--target``, is at least ``--limit``
percent (1 by default).
"""

from __future__ import annotations

import argparse
import gc
import os
import sys
import time
from pathlib import Path

import numpy as np
import psutil

import teachers
from sim.hfo import HFOConfig, HFOGame
from sim.trial import TrialLoop

ROOT = Path(__file__).resolve().parents[1]


def rss(process: psutil.Process) -> int:
    return process.memory_info().rss


class Sampler:
    """RSS samples every ``every`` trials after ``warmup`` trials."""

    def __init__(self, warmup: int, every: int, process: psutil.Process | None, collect: bool = False):
        self.warmup, self.every, self.process, self.collect = warmup, every, process, collect
        self.trials, self.samples = 0, []
        self.started = time.perf_counter()

    def trial_done(self) -> None:
        self.trials += 1
        counted = self.trials - self.warmup
        if counted == 0:
            if self.process.pid == os.getpid():
                gc.collect()
            self.started = time.perf_counter()
        if counted >= 0 and counted % self.every == 0:
            if self.collect and self.process.pid == os.getpid():
                gc.collect()
            self.samples.append((counted, rss(self.process)))

    def report(self, name: str, target: int, limit: float) -> bool:
        counted = self.trials - self.warmup
        if counted < 1 or len(self.samples) < 2:
            print(f"{name}: too few trials after the warm-up to measure")
            return False
        elapsed = time.perf_counter() - self.started
        x, y = np.array(self.samples, dtype=np.float64).T
        start, end = y[0], y[-1]
        slope = float(np.polyfit(x, y, 1)[0])  # bytes per trial
        growth = 100.0 * (end - start) / start
        projected = 100.0 * slope * target / start
        print(
            f"{name}: {counted} trials in {elapsed:.0f} s ({counted / elapsed:.1f}/s) after {self.warmup} warm-up; "
            f"RSS {start / 2**20:.1f} -> {end / 2**20:.1f} MiB ({growth:+.3f}%); "
            f"slope {slope:+.1f} B/trial, {projected:+.3f}% over {target} trials"
        )
        return max(growth, projected) < limit


def in_process(args) -> bool:
    config = HFOConfig(seed=args.seed, frames_per_trial=args.frames_per_trial)
    loop = TrialLoop(HFOGame(config))
    policies = [teachers.make("teacher"), teachers.make("goalie")]
    loop.check_policies(policies)
    sampler = Sampler(args.warmup, args.every, psutil.Process(), args.collect)
    for trial in range(args.warmup + args.trials):
        loop.play(trial, policies)
        sampler.trial_done()
    return sampler.report("in-process", args.target, args.limit)


def served(args) -> bool:
    sys.path.insert(0, str(ROOT / "tests"))
    from server_support import TOUCHLINE, Process, free_endpoint

    from sim.server import MatchServer, ServeOptions

    endpoint = free_endpoint()
    total = args.served_warmup + args.served_trials
    config = HFOConfig(seed=args.seed, frames_per_trial=args.frames_per_trial, trials=total)
    sampler = Sampler(args.served_warmup, args.served_every, psutil.Process(), args.collect)
    agent = Sampler(args.served_warmup, args.served_every, None)  # the client's RSS, sampled alongside

    def on_trial(_record) -> None:
        sampler.trial_done()
        if agent.process is not None:
            agent.trial_done()

    options = ServeOptions(listen=(endpoint,), deadline_ms=30000)
    seats = [None, teachers.make("goalie")]
    with MatchServer(config, seats, options=options, keep_records=False, on_trial=on_trial) as server:
        client = Process(TOUCHLINE + ["play", "--policy", "teacher", "--team", "offense", "--connect", endpoint])
        try:
            if not server.wait_for_seats(timeout=60):
                print("served: the client did not join within 60 s:\n" + client.output)
                return False
            agent.process = psutil.Process(client.popen.pid)
            server.run()
            client.finish(60)
        finally:
            client.kill()
    ok = sampler.report("served (server)", args.target, args.limit)
    return agent.report("served (client)", args.target, args.limit) and ok


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20000, help="in-process trials after the warm-up")
    parser.add_argument("--warmup", type=int, default=500)
    parser.add_argument("--every", type=int, default=1000, help="an RSS sample every N trials")
    parser.add_argument("--served-trials", type=int, default=1000, help="served trials after the warm-up (0: none)")
    parser.add_argument("--served-warmup", type=int, default=100)
    parser.add_argument("--served-every", type=int, default=100)
    parser.add_argument("--frames-per-trial", type=int, default=1000, help="HFO's trial length limit")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--target", type=int, default=100_000, help="trials to extrapolate the growth to")
    parser.add_argument("--limit", type=float, default=1.0, help="percent growth that fails the run")
    parser.add_argument(
        "--collect", action="store_true", help="a full garbage collection before each sample (held, not pending)"
    )
    args = parser.parse_args(argv)
    for name in ("trials", "warmup", "served_trials", "served_warmup", "target"):
        if getattr(args, name) < 0:
            parser.error(f"--{name.replace('_', '-')} must be >= 0")
    for name in ("every", "served_every", "frames_per_trial"):
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')} must be >= 1")
    print(f"pid {os.getpid()}, frames_per_trial {args.frames_per_trial}")
    ok = in_process(args) if args.trials else True
    if args.served_trials:
        ok = served(args) and ok
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
