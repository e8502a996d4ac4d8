"""Full-match speed: server cycles per second of a match between two formation teams, 22 players,
in one process (``sim.match_game``), with every player's view built from its perception.

Prints ``name: value`` lines: ``full_match_cycles_per_s`` (and ``_fullstate``, where every player
knows the state exactly) is the median over ``--seeds`` matches with their spread (the slowest and
the fastest), then where a cycle's time goes, summed over those matches: the engine and the
referees (``Match.step``, with the commands checked), perception (``Perception.update``), the views
(``MatchGame.views`` for both teams) and the teams' decisions (``act``). The loop is
``play_match``'s, with a clock around each part. Run: ``python bench/full_match.py`` (the real
halves of 3000 cycles; ``--half-time 500`` for a quick look).
"""

from __future__ import annotations

import argparse
import statistics
import time

from sim.match import LEFT, MatchRules
from sim.match_game import MatchGame, _safe
from teachers.teams import make_team

PARTS = ("engine_and_referees", "perception", "views", "decisions")


def timed_match(half_time: int, seed: int, fullstate: bool) -> tuple[int, float, dict[str, float]]:
    """One match of two formation teams: its cycles, its seconds and the seconds of each part."""
    rules = MatchRules(half_time=half_time, nr_extra_halfs=0)
    clock = time.perf_counter
    started = clock()
    game = MatchGame(rules=rules, seed=seed, fullstate=fullstate)
    left, right = make_team("formation"), make_team("formation")
    left.reset(LEFT, 11, seed)
    right.reset(-LEFT, 11, seed + 1)
    parts = dict.fromkeys(PARTS, 0.0)
    perception = game.perception
    update = perception.update

    def timed_update(world) -> None:
        t = clock()
        update(world)
        parts["perception"] += clock() - t

    perception.update = timed_update  # the same call, timed
    cycles = 0
    while not game.match.over:
        t0 = clock()
        left_views = game.views(LEFT)
        right_views = game.views(-LEFT)
        t1 = clock()
        left_commands = _safe(left, left_views)
        right_commands = _safe(right, right_views)
        t2 = clock()
        game.step(left_commands, right_commands)
        t3 = clock()
        parts["views"] += t1 - t0
        parts["decisions"] += t2 - t1
        parts["engine_and_referees"] += t3 - t2
        cycles += 1
    seconds = clock() - started
    parts["engine_and_referees"] -= parts["perception"]
    return cycles, seconds, parts


def report(name: str, half_time: int, seeds: int, fullstate: bool) -> None:
    rates, cycles_total, seconds_total = [], 0, 0.0
    parts_total = dict.fromkeys(PARTS, 0.0)
    for seed in range(seeds):
        cycles, seconds, parts = timed_match(half_time, seed, fullstate)
        rates.append(cycles / seconds)
        cycles_total += cycles
        seconds_total += seconds
        for part, value in parts.items():
            parts_total[part] += value
    runs = ", ".join(f"{rate:.0f}" for rate in rates)
    print(
        f"{name}: {statistics.median(rates):.0f}  (spread {min(rates):.0f}..{max(rates):.0f}; "
        f"runs: {runs}; {cycles_total} cycles)"
    )
    accounted = sum(parts_total.values())
    split = ", ".join(
        f"{part} {1e3 * value / cycles_total:.3f} ms ({100 * value / seconds_total:.0f}%)"
        for part, value in parts_total.items()
    )
    other = 1e3 * (seconds_total - accounted) / cycles_total
    print(f"{name}_split_per_cycle: {split}, other {other:.3f} ms")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--half-time", type=int, default=3000, help="cycles per half (rcssserver's 3000)")
    parser.add_argument("--seeds", type=int, default=3, help="matches per figure (seeds 0..n-1)")
    args = parser.parse_args()
    if args.half_time < 1 or args.seeds < 1:
        parser.error("--half-time and --seeds must be at least 1")
    timed_match(20, 0, False)  # compile the numba kernels before timing
    timed_match(20, 0, True)
    report("full_match_cycles_per_s", args.half_time, args.seeds, fullstate=False)
    report("full_match_fullstate_cycles_per_s", args.half_time, args.seeds, fullstate=True)


if __name__ == "__main__":
    main()
