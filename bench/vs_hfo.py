"""The same policies in Touchline and in the real HFO: outcomes, tests between them, and speed.

For each offense policy (``teacher``, ``offense``, ``random`` by default; any spec ``touchline
evaluate`` takes, a checkpoint file included) in 1v1, N trials each:

- Touchline in-process (``sim.hfo.run_trials``) against Touchline's goalie;
- Touchline over zenoh: the same trials served by ``MatchServer``, each agent a ``touchline play``
  process (``--net-trials``; they must end exactly as in-process, which the bench checks);
- the real HFO with Touchline's goalie as HFO's defense agent (``--agent-play-goalie``): the same
  policies on both sides, so outcome differences are the engines';
- the real HFO against HFO's own agent2d goalie npc (the setting researchers report on).

Noise on, HFO's default placement and limits in both. Each HFO row is tested against the Touchline
row: a chi-square test on the four outcome counts, a two-proportion z-test on the goal rate and
Newcombe's 95% interval of the goal rates' difference. ``--seed`` repeated adds ``--trials`` trials
per seed to every row.
Speed: HFO's sync-mode cycles per second (server cycles over the trial loop's wall time, all 22
player processes running) against Touchline's in-process and networked cycles per second, as ratios.

    python bench/vs_hfo.py --hfo-dir DIR [--trials 100] [--policy teacher --policy runs/agents/models/mlp.pt]
                           [--seed 1 --seed 2] [--net-trials 100] [--fullstate] [--deterministic] [--no-npc] [--json]

Without HFO (no ``--hfo-dir`` and no ``TOUCHLINE_HFO_DIR``) it prints why and exits 0. One HFO
instance runs at a time. Each row goes to stderr as it finishes; the tables and tests come at the end.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import teachers
from agents.hfo.evaluate import outcome_test
from agents.policies import resolve_policy
from sim.hfo import OUTCOMES, HFOConfig, run_trials
from sim.reference.driver import run_trials_in_hfo
from sim.reference.locate import HFONotFound, find_hfo
from sim.stats import difference_interval, outcome_summary, two_proportion_test


def touchline_row(policy_name: str, configs: list[HFOConfig]) -> tuple[dict, list]:
    warm_up = configs[0].replace(trials=3, seed=configs[0].seed + 10_000)
    run_trials(warm_up, [resolve_policy(policy_name), teachers.make("goalie")])
    started = time.perf_counter()  # after the warm-up above: numba compiles the kernels on first use
    records = [r for c in configs for r in run_trials(c, [resolve_policy(policy_name), teachers.make("goalie")])]
    seconds = time.perf_counter() - started
    return _row(policy_name, "touchline goalie", "touchline", records, sum(r.cycles for r in records), seconds), records


def network_row(policy_name: str, config: HFOConfig, in_process: list) -> dict:
    """The first ``config.trials`` trials served over zenoh; they must end as they did in-process."""
    from net_speed import networked  # bench/ is the script's directory, on sys.path

    run = networked(config, offense=policy_name)
    records, seconds = run["records"], run["cycles"] / run["rate"]
    same = [(r.outcome, r.cycles) for r in records] == [(r.outcome, r.cycles) for r in in_process[: len(records)]]
    if not same:
        raise SystemExit(f"bench/vs_hfo.py: {policy_name} over zenoh did not play the in-process trials")
    return _row(policy_name, "touchline goalie", "tl (zenoh)", records, run["cycles"], seconds)


def hfo_row(policy_name: str, configs: list[HFOConfig], hfo_dir, goalie: str) -> dict:
    records, cycles, seconds = [], 0, 0.0
    for config in configs:  # one HFO run per seed
        defense = teachers.make("goalie") if goalie == "agent" else None
        run = run_trials_in_hfo(config, [resolve_policy(policy_name), defense], hfo_dir=hfo_dir)
        records, cycles, seconds = records + list(run.records), cycles + run.cycles, seconds + run.seconds
    label = "touchline goalie" if goalie == "agent" else "agent2d goalie npc"
    return _row(policy_name, label, f"hfo ({goalie})", records, cycles, seconds)


def _label(spec: str) -> str:
    """A policy's name in the tables: a checkpoint by its file name without the suffix."""
    return Path(spec).stem if spec.endswith(".pt") else spec


def _row(policy, goalie, engine, records, cycles, seconds) -> dict:
    summary = outcome_summary(records)
    return {
        "policy": _label(policy),
        "goalie": goalie,
        "engine": engine,
        "summary": summary,
        "cycles": int(cycles),
        "seconds": round(seconds, 3),
        "cycles_per_second": cycles / seconds if seconds > 0 else 0.0,
    }


def compare_rows(reference: dict, other: dict) -> dict:
    a, b = reference["summary"], other["summary"]
    chi2, p_outcomes = outcome_test(a, b)
    goals_a, goals_b = a["outcomes"]["GOAL"]["count"], b["outcomes"]["GOAL"]["count"]
    z, p_goal = two_proportion_test(goals_a, a["trials"], goals_b, b["trials"])
    return {
        "goal_difference": b["outcomes"]["GOAL"]["rate"] - a["outcomes"]["GOAL"]["rate"],
        "goal_difference_ci95": list(difference_interval(goals_a, a["trials"], goals_b, b["trials"])),
        "chi2": chi2,
        "p_outcomes": p_outcomes,
        "z_goal": z,
        "p_goal": p_goal,
        "speed_ratio": reference["cycles_per_second"] / other["cycles_per_second"] if other["cycles_per_second"] else 0,
    }


def format_rows(rows: list[dict]) -> str:
    names = [o.name for o in OUTCOMES]
    header = (
        f"{'policy':<20} {'goalie':<19} {'engine':<11} {'trials':>6} "
        + " ".join(f"{n[:9]:>9}" for n in names)
        + f" {'mean cyc':>8} {'cycles/s':>9}"
    )
    lines = [header, "-" * len(header)]
    for row in rows:
        s = row["summary"]
        cells = " ".join(f"{100 * s['outcomes'][n]['rate']:8.1f}%" for n in names)
        lines.append(
            f"{row['policy']:<20} {row['goalie']:<19} {row['engine']:<11} {s['trials']:>6} {cells} "
            f"{s['mean_cycles']:8.1f} {row['cycles_per_second']:9.0f}"
        )
    return "\n".join(lines)


def format_tests(tests: list[dict]) -> str:
    header = (
        f"{'policy':<20} {'HFO row':<11} {'goal HFO-T':>10} {'95% CI':>15} {'chi2':>7} {'p (outc.)':>10}"
        f" {'p (goal)':>9} {'speed T/HFO':>12} {'zenoh/HFO':>10}"
    )
    lines = [header, "-" * len(header)]
    for t in tests:
        lines.append(
            f"{t['policy']:<20} {t['engine']:<11} {100 * t['goal_difference']:+9.1f}% "
            f"{'[{:+.1f}, {:+.1f}]'.format(*(100 * v for v in t['goal_difference_ci95'])):>15} {t['chi2']:7.2f} "
            f"{t['p_outcomes']:10.3g} {t['p_goal']:9.3g} {t['speed_ratio']:11.1f}x "
            + (f"{t['net_speed_ratio']:9.2f}x" if "net_speed_ratio" in t else f"{'-':>10}")
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--hfo-dir", help="a built HFO (default: $TOUCHLINE_HFO_DIR)")
    parser.add_argument(
        "--trials", type=int, default=100, help="trials per policy and engine (the issue's figure: 1000)"
    )
    parser.add_argument("--policy", action="append", help="offense policies (default: teacher, offense, random)")
    parser.add_argument(
        "--seed", type=int, action="append", help="trial seeds; each adds --trials trials to every row (default: 1)"
    )
    parser.add_argument("--no-npc", action="store_true", help="skip the runs against HFO's agent2d goalie npc")
    parser.add_argument(
        "--fullstate", action="store_true", help="HFO's --fullstate in both engines (no view cone, no noise in sight)"
    )
    parser.add_argument(
        "--deterministic",
        action="store_true",
        help="HFO's --deterministic in both engines (no movement, kick or ball noise in the server)",
    )
    parser.add_argument(
        "--net-trials",
        type=int,
        default=100,
        help="the first N trials also over zenoh, each agent a `touchline play` process (0: not measured)",
    )
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    try:
        hfo_dir = find_hfo(args.hfo_dir)
    except HFONotFound as error:
        print(f"bench/vs_hfo.py skipped: {error}")
        return 0
    seeds = args.seed or [1]
    configs = [
        HFOConfig(trials=args.trials, seed=seed, fullstate=args.fullstate, deterministic=args.deterministic)
        for seed in seeds
    ]
    rows, tests = [], []

    def add(row: dict) -> None:
        """Keep a row, and print it to stderr at once: a run killed later still leaves its finished rows."""
        rows.append(row)
        print(format_rows([row]).splitlines()[-1], file=sys.stderr, flush=True)

    for name in args.policy or ["teacher", "offense", "random"]:
        reference, records = touchline_row(name, configs)
        add(reference)
        served = None
        if args.net_trials > 0:
            served = network_row(name, configs[0].replace(trials=min(args.net_trials, args.trials)), records)
            add(served)
        for goalie in ("agent",) if args.no_npc else ("agent", "npc"):
            row = hfo_row(name, configs, hfo_dir, goalie)
            add(row)
            test = {"policy": _label(name), "engine": row["engine"], **compare_rows(reference, row)}
            if served is not None and row["cycles_per_second"]:
                test["net_speed_ratio"] = served["cycles_per_second"] / row["cycles_per_second"]
            tests.append(test)
    if args.json:
        print(
            json.dumps(
                {
                    "trials": args.trials,
                    "seeds": seeds,
                    "fullstate": args.fullstate,
                    "deterministic": args.deterministic,
                    "rows": rows,
                    "tests": tests,
                },
                indent=1,
            )
        )
        return 0
    sight = ("full state" if args.fullstate else "noise on") + (", no server noise" if args.deterministic else "")
    print(
        f"1v1, {args.trials * len(seeds)} trials per row (seeds {', '.join(map(str, seeds))}), {sight}; "
        "Touchline in-process vs the real HFO (sync)"
    )
    print(format_rows(rows))
    print("\nEach HFO row against the Touchline row of the same policy (chi-square on the four outcomes,")
    print("two-proportion z on goals, Newcombe's 95% interval of the goal difference; p > 0.01: not shown")
    print("different), and the speed ratios (Touchline in-process and over zenoh, both agents remote, over")
    print("HFO's sync mode):")
    print(format_tests(tests))
    return 0


if __name__ == "__main__":
    sys.exit(main())
