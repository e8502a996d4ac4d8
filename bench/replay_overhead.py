"""How much keeping match logs slows trials. Three loops over the same trials, interleaved in every
repetition so that machine noise hits them alike; times are this process's CPU time
(time.process_time), which other load on a shared machine disturbs far less than wall time:

- ``run_trials``: sim.hfo's loop (one game reused for all trials);
- ``unlogged``: the league's loop with logging off (``matchlog.play_trials(record=False)``: the same
  trial loop, no digest, no arrays, no file);
- ``logged``: the league's loop as tournaments run it: digest, arrays kept, the match log written.

The logging overhead is logged / unlogged; logged / run_trials is printed beside it (both loops are
``sim.trial.TrialLoop``: it adds only what the league's path does around it)."""

from __future__ import annotations

import argparse
import statistics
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
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    config = HFOConfig(offense=1, defense=1, trials=args.trials, seed=1)
    make = lambda: [teachers.make("teacher"), teachers.make("goalie")]  # noqa: E731
    run_trials(config, make(), trials=5)  # warm-up (compilation, imports)
    matchlog.play_trials(config, make(), range(5))
    folder = Path(tempfile.mkdtemp())
    times: dict[str, list[float]] = {"run_trials": [], "unlogged": [], "logged": []}
    for _ in range(args.repeats):
        started = time.process_time()
        run_trials(config, make())
        times["run_trials"].append(time.process_time() - started)
        started = time.process_time()
        matchlog.play_trials(config, make(), range(args.trials), record=False)
        times["unlogged"].append(time.process_time() - started)
        started = time.process_time()
        logs = matchlog.play_trials(config, make(), range(args.trials))
        matchlog.write(folder / "bench.npz", config, ServerParams(), ["teacher", "goalie"], logs)
        times["logged"].append(time.process_time() - started)
    writes = {}
    for compress in (False, True):
        started = time.process_time()
        matchlog.write(
            folder / f"write{compress}.npz", config, ServerParams(), ["teacher", "goalie"], logs, compress=compress
        )
        writes[compress] = (time.process_time() - started, (folder / f"write{compress}.npz").stat().st_size)
    ratios = [logged / unlogged - 1 for logged, unlogged in zip(times["logged"], times["unlogged"], strict=True)]
    medians = {name: statistics.median(values) for name, values in times.items()}
    print(f"{args.trials} trials x {args.repeats} repetitions, median CPU s of this process (min-max):")
    for name, values in times.items():
        print(f"  {name:10s} {medians[name]:.3f} ({min(values):.3f}-{max(values):.3f})")
    best = min(times["logged"]) / min(times["unlogged"]) - 1
    print(
        f"logging overhead, logged vs unlogged: median {100 * statistics.median(ratios):+.1f}%, best of each "
        f"{100 * best:+.1f}% "
        f"(per repetition: {', '.join(f'{100 * r:+.1f}%' for r in ratios)}); "
        f"logged vs run_trials: {100 * (medians['logged'] / medians['run_trials'] - 1):+.1f}%; "
        f"match log {(folder / 'bench.npz').stat().st_size / 1024:.0f} KiB"
    )
    print(
        f"writing the {args.trials} trials: stored {writes[False][0]:.3f} s ({writes[False][1] / 1024:.0f} KiB), "
        f"deflated at level 1 (compress=True) {writes[True][0]:.3f} s ({writes[True][1] / 1024:.0f} KiB)"
    )


if __name__ == "__main__":
    main()
