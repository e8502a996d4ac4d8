"""docs/results/hfo_baselines.md: each hand-coded offense policy against the goalie.

Run: ``touchline reproduce baselines [--trials 1000] [--seed 1]``.
"""

from __future__ import annotations

import time
from pathlib import Path

from agents.policies import resolve_policy
from league.stats import outcome_summary
from sim.features import distance_from_proximity
from sim.hfo import OUTCOMES, HFOConfig, run_trials
from sim.params import ConfigError
from teachers.hfo import ThesisTeacher

OFFENSE = ("teacher", "offense", "random")
#: the thesis's teacher against HFO's agent2d goalie (its Table 8.1), in %
THESIS_TEACHER = {"GOAL": 44.37, "CAPTURED_BY_DEFENSE": 51.43, "OUT_OF_BOUNDS": 4.19, "OUT_OF_TIME": 0.0}


def write_baselines(trials: int = 1000, seed: int = 1, out="docs/results/hfo_baselines.md", *, log=print) -> Path:
    """Play ``trials`` 1v1 trials of each of ``OFFENSE`` against the goalie and write the page."""
    if trials < 1:
        raise ConfigError(f"--trials must be >= 1, got {trials}")
    rows = []
    for name in OFFENSE:
        started = time.perf_counter()
        records = run_trials(HFOConfig(trials=trials, seed=seed), [resolve_policy(name), resolve_policy("goalie")])
        seconds = time.perf_counter() - started
        rows.append((name, outcome_summary(records), seconds))
        log(f"{name}: done in {seconds:.1f} s")
    lines = [
        "# HFO baselines: hand-coded offense against the goalie",
        "",
        f"1v1 (one offense player against the goalie), {trials} trials per row, seed {seed}, "
        "noise on, HFO defaults (untouched 100, 1000 frames per trial). Rates with 95% Wilson intervals.",
        "",
        f"Regenerate: `touchline reproduce baselines --trials {trials} --seed {seed}`",
        "",
        "| offense | " + " | ".join(o.name for o in OUTCOMES) + " | mean cycles | seconds |",
        "|---|" + "---|" * (len(OUTCOMES) + 2),
    ]
    for name, summary, seconds in rows:
        cells = []
        for outcome in OUTCOMES:
            entry = summary["outcomes"][outcome.name]
            low, high = entry["ci95"]
            cells.append(f"{100 * entry['rate']:.1f}% [{100 * low:.1f}, {100 * high:.1f}]")
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {summary['mean_cycles']:.1f} | {seconds:.1f} |")
    lines += [
        "",
        "For comparison, the thesis's teacher against HFO's agent2d goalie (its Table 8.1): "
        + ", ".join(f"{k} {v}%" for k, v in THESIS_TEACHER.items())
        + ".",
        "",
        "- `teacher`: the thesis's hand-coded teacher (shoot at the top post from within "
        f"{distance_from_proximity(ThesisTeacher.shoot_proximity):.1f} m, dribble otherwise, dash to the ball; "
        'never turns; its threshold measured in the real HFO, docs/FIDELITY.md, "The thesis teacher").',
        "- `offense`: the stronger hand-coded player (faces the ball, dribbles around the nearest defender, "
        "shoots at the corner the goalie leaves open).",
        "- `random`: uniformly random dash, turn and kick commands.",
        "",
        "The goalie (`teachers.goalie.Agent2dGoalie`) is agent2d's goalie, HFO's goalie npc, re-written to "
        'decide from its own feature vector (docs/FIDELITY.md, "The goalie"). Against the npc in the real HFO '
        "with noise on, the teacher scores 23-32% and `offense` 16-23% (150-200 trials per seed): the "
        "teacher's rate is matched here, `offense` scores more here than there; "
        "`python bench/vs_hfo.py --hfo-dir DIR` plays both engines side by side.",
        "",
    ]
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines))
    log(f"wrote {out}")
    return out


__all__ = ["OFFENSE", "THESIS_TEACHER", "write_baselines"]
