"""How much keeping match logs slows trials: plain run_trials vs the league's logged loop (arrays
kept and written as a compressed match log). Prints seconds and the overhead in percent."""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import teachers
from sim import matchlog
from sim.hfo import HFOConfig, run_trials
from sim.params import ServerParams


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    config = HFOConfig(offense=1, defense=1, trials=args.trials, seed=1)
    make = lambda: [teachers.make("teacher"), teachers.make("goalie")]  # noqa: E731
    run_trials(config, make(), trials=5)  # warm-up (compilation, imports)
    plain, logged = [], []
    folder = Path(tempfile.mkdtemp())
    for _ in range(args.repeats):
        started = time.perf_counter()
        run_trials(config, make())
        plain.append(time.perf_counter() - started)
        started = time.perf_counter()
        logs = matchlog.play_trials(config, make(), range(args.trials))
        matchlog.write(folder / "bench.npz", config, ServerParams(), ["teacher", "goalie"], logs)
        logged.append(time.perf_counter() - started)
    best_plain, best_logged = min(plain), min(logged)
    print(f"{args.trials} trials, best of {args.repeats}: run_trials {best_plain:.2f} s, logged + written "
          f"{best_logged:.2f} s, overhead {100 * (best_logged / best_plain - 1):+.1f}% "
          f"(match log {(folder / 'bench.npz').stat().st_size / 1024:.0f} KiB)")


if __name__ == "__main__":
    main()
