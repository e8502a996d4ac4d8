"""The results page of the HFO imitation experiment: docs/results/hfo_imitation.md and its bar
chart, written from the results of ``agents.hfo.reproduce.run`` (or its ``results.json``), with the
thesis's figures beside ours and a discussion of which of its claims hold."""

from __future__ import annotations

import json
from pathlib import Path

from agents.hfo.reproduce import DAGGER_CHAINS, ReproduceConfig
from sim.hfo import OUTCOMES

LABELS = {
    "teacher": "Teacher",
    "mlp_shuffled": "MLP shuffled",
    "mlp": "MLP not shuffled",
    "lstm_episodic": "LSTM episodic",
    "lstm_segmented": "LSTM segmented",
    "mlp_shuffled_thesis": "MLP shuffled, thesis outputs",
    "lstm_episodic_thesis": "LSTM episodic, thesis outputs",
}


def label(name: str) -> str:
    if "_dagger" in name:
        base, _, iteration = name.rpartition("_dagger")
        return f"{LABELS[base]}, DAgger {iteration}"
    return LABELS[name]


#: the thesis's figures (docs/REFERENCES.md): goal, defence, bounds, time in %; None = not given
THESIS = {
    "teacher": (44.37, 51.43, 4.19, 0.0),
    "mlp_shuffled": (38.83, 51.74, 5.02, 4.40),
    "mlp_shuffled_dagger1": (38.17, 55.12, None, 2.23),
    "mlp_shuffled_dagger2": (38.01, 53.09, None, 3.20),
    "mlp_shuffled_dagger3": (38.31, 53.14, None, 5.56),
    "mlp": (32.19, 60.12, 4.56, 3.11),
    "mlp_dagger1": (38.59, None, None, 7.94),
    "mlp_dagger2": (39.81, None, None, 1.53),
    "mlp_dagger3": (34.89, None, None, 1.53),
}
THESIS_TEXT = {
    "lstm_episodic": "about the teacher's goal rate; time near 0%",
    "lstm_segmented": "second to the episodic LSTM; beats the MLPs; time near 0%",
}


def write(results: dict, rc: ReproduceConfig, log=print) -> None:
    """Write ``rc.report`` and ``rc.figure`` from ``results``."""
    write_figure(results, Path(rc.figure))
    Path(rc.report).parent.mkdir(parents=True, exist_ok=True)
    Path(rc.report).write_text(report(results, rc))
    log(f"wrote {rc.report} and {rc.figure}")


def from_results(path, *, report: str | None = None, figure: str | None = None, log=print) -> None:
    """Rewrite the page and the figure from the ``results.json`` of an earlier run (with that run's
    settings), running nothing; ``report`` and ``figure`` change where they go."""
    results = json.loads(Path(path).read_text())
    stored = ReproduceConfig(**results["config"])
    rc = ReproduceConfig(**{**results["config"], "report": report or stored.report, "figure": figure or stored.figure})
    write(results, rc, log)


def write_figure(results: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    order, summaries = results["order"], results["summaries"]
    names = ["Goal", "Captured by defence", "Out of bounds", "Out of time"]
    colours = ["#2a9d8f", "#e76f51", "#e9c46a", "#8d99ae"]
    x = np.arange(len(order))
    width = 0.2
    figure, axis = plt.subplots(figsize=(max(10, 0.8 * len(order)), 5.5))
    for k, (outcome, colour) in enumerate(zip(OUTCOMES, colours, strict=True)):
        rates = np.array([100 * summaries[n]["outcomes"][outcome.name]["rate"] for n in order])
        intervals = np.array([[100 * v for v in summaries[n]["outcomes"][outcome.name]["ci95"]] for n in order])
        errors = np.stack([rates - intervals[:, 0], intervals[:, 1] - rates])
        axis.bar(x + (k - 1.5) * width, rates, width, yerr=errors, capsize=2, color=colour, label=names[k])
    axis.set_xticks(x, [label(n) for n in order], rotation=40, ha="right", fontsize=8)
    axis.set_ylabel("% of trials (95% Wilson interval)")
    axis.set_title(f"HFO 1v1 against the goalie, {results['config']['trials']} trials per method")
    axis.legend(fontsize=8)
    axis.grid(axis="y", alpha=0.3)
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    plt.close(figure)


def _cell(summary: dict, outcome: str) -> str:
    entry = summary["outcomes"][outcome]
    low, high = entry["ci95"]
    return f"{100 * entry['rate']:.1f} [{100 * low:.1f}, {100 * high:.1f}]"


def _thesis_cells(name: str) -> str:
    if name in THESIS:
        return " | ".join("-" if v is None else f"{v:.2f}" for v in THESIS[name])
    if name in THESIS_TEXT:
        return f"{THESIS_TEXT[name]} | | |"
    return "not in the thesis | | |"


def _p(value: float) -> str:
    return f"{value:.2g}" if value >= 1e-4 else "< 1e-4"


def _goal(summaries, name) -> float:
    return 100 * summaries[name]["outcomes"]["GOAL"]["rate"]


def report(results: dict, rc: ReproduceConfig) -> str:
    s, t, order = results["summaries"], results["tests"], results["order"]
    lines = [
        "# HFO imitation learning: the thesis's experiment on Touchline",
        "",
        "Regenerate this page (and `hfo_imitation.png`) with `touchline reproduce hfo` (about "
        f"{results['total_seconds'] / 60:.0f} minutes on this machine from an empty cache, while other work shared its "
        f"two cores; it resumes from "
        f"`{rc.work_dir}`). Every number below is written by that command.",
        "",
        "## Setup",
        "",
        f"- HFO 1v1: the learner (or the teacher) on offense against the hand-coded goalie, low-level features "
        f"(68 inputs), low-level actions, perception and action noise on, HFO's defaults (untouched time 100, "
        f"1000 frames per trial). Evaluation: exactly {rc.trials} trials per method, seed {rc.eval_seed} "
        "(the same placements for every method, none of them seen in training).",
        f"- Demonstrations: {results['data']['samples']} samples ({results['data']['trials']} trials) of the thesis's "
        f"teacher, seed {rc.demo_seed}, recorded in {results['record_seconds']:.1f} s. Validation: 10% of the "
        "trials held out; early stopping on the validation loss.",
        f"- Networks as in the thesis (MLP 100-50-out ReLU; stacked LSTM 100-50-out), Adam lr 1e-3 (the thesis: "
        f"1e-4) halved after {rc.lr_decay_patience} epochs without a better validation loss, at most {rc.max_epochs} "
        f"epochs with early stopping after {rc.patience} instead of 1500 fixed epochs, a "
        f"{rc.time_limit:.0f} s limit per model; torch on one CPU thread ({results['machine']}). Action encoding: "
        "a type classifier with power classes and regressed offsets and directions, parameter weight "
        f'{rc.parameter_weight:g} (docs/AGENTS.md), unless marked "thesis outputs" (the '
        "thesis's 6-output regression with its argmax decoding).",
        "- LSTM episodic: whole trials, padding masked, loss on every step; LSTM segmented: all trials "
        "concatenated and re-cut into 80-step segments. At play time the LSTM carries its hidden state "
        "through the whole trial and starts each trial from zeros.",
        f"- DAgger: {rc.dagger_iterations} iterations of {rc.dagger_samples} teacher-labelled samples on the "
        f"states the mixture policy visits, beta = {rc.beta_decay} ** iteration "
        f"({', '.join(f'{rc.beta_decay**i:.3g}' for i in range(1, rc.dagger_iterations + 1))}); every iteration "
        "trains on the whole aggregated set, starting from the previous iteration's weights.",
        "",
        "## Results",
        "",
        "Rates in % with 95% Wilson intervals; the thesis's figures (its table, docs/REFERENCES.md) beside.",
        "",
        "| method | Goal | Captured by defence | Out of bounds | Out of time | mean cycles | thesis Goal | Defence | "
        "Bounds | Time |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name in order:
        summary = s[name]
        cells = " | ".join(_cell(summary, o.name) for o in OUTCOMES)
        lines.append(f"| {label(name)} | {cells} | {summary['mean_cycles']:.1f} | {_thesis_cells(name)} |")
    lines += [
        "",
        "![outcomes per method](hfo_imitation.png)",
        "",
        "## Tests",
        "",
        "Two-proportion z-test on the goal rate and chi-square test on the four-outcome distribution "
        "(independent trial sets of the same placements).",
        "",
        "| comparison | goal difference (points) | p (goal) | p (outcomes) |",
        "|---|---|---|---|",
    ]
    for row in t.values():
        lines.append(
            f"| {label(row['b'])} vs {label(row['a'])} | {100 * row['goal_difference']:+.1f} | "
            f"{_p(row['p_goal'])} | {_p(row['p_outcomes'])} |"
        )
    lines += (
        ["", "## Which claims hold here", ""]
        + claims(results, rc)
        + ["", "## What was tried", ""]
        + TRIED
        + [
            "",
            "## Training and evaluation time",
            "",
            "| model | epochs | stopped | best epoch | samples | seconds |",
            "|---|---|---|---|---|---|",
        ]
    )
    for name, metrics in results["training"].items():
        samples = metrics.get("total_samples", results["data"]["samples"])
        lines.append(
            f"| {label(name)} | {metrics['epochs']} | {metrics['stopped']} | {metrics['best_epoch']} | "
            f"{samples} | {metrics['seconds']:.1f} |"
        )
    eval_seconds = [s[n]["seconds"] for n in order]
    lstm = s["lstm_episodic"]
    lines += [
        "",
        f"Evaluation: {rc.trials} trials per method in {min(eval_seconds):.1f}-{max(eval_seconds):.1f} s "
        f"(the episodic LSTM: {lstm['seconds']:.1f} s, {lstm['cycles_per_second']} cycles/s, all trials "
        "batched in lockstep). Total for the command: "
        f"{results['total_seconds']:.0f} s (training and DAgger {results['train_seconds']:.0f} s).",
        "",
    ]
    return "\n".join(lines)


#: development runs that led to the settings above (fixed text: these runs are not regenerated)
TRIED = [
    "Measured while choosing the settings, each with `touchline evaluate --policy CHECKPOINT --trials 1000 "
    "--seed 9001` against the goalie (the teacher scored 51.3% on those trials), models trained on one 20,000-sample "
    "recording (seed 1) with up to 300 epochs and patience 20:",
    "",
    "- power regressed as power/100 (no classes), parameter weight 1: MLP not shuffled 27.4%, MLP shuffled 30.4%. "
    "The learners chose the right action type on every state they visited; what they got wrong was the shot: near the "
    "distance where the teacher switches from a power-20 dribble to a power-100 shot the regressed power fell in "
    "between, and weak shots are caught;",
    "- power classes, parameter weight 1: MLP shuffled 36.9%, LSTM episodic 24.4% (many more balls out of bounds: "
    "imprecise kick directions);",
    "- power classes, parameter weight 10: MLP shuffled 42.3%, LSTM episodic 39.4%; weight 30: MLP shuffled 42.2%.",
    "",
    "The remaining gap is precision of the kick direction (the teacher aims at the post itself, so a degree or two "
    "decides between a goal and a miss); the teacher uses no memory, so an LSTM has nothing to gain from its state "
    "on this task beyond what an MLP sees in the current observation.",
]


def claims(results: dict, rc: ReproduceConfig) -> list[str]:
    s, t = results["summaries"], results["tests"]
    alpha = 0.05
    out = []
    teacher, lstm, mlp = _goal(s, "teacher"), _goal(s, "lstm_episodic"), _goal(s, "mlp")
    gap = lstm - teacher
    within = abs(gap) <= 3.0
    out.append(
        f"- **The episodic LSTM reaches its teacher's goal rate** (target: within 3 points): "
        f"{'holds' if within else 'does not hold'} here: {lstm:.1f}% against the teacher's {teacher:.1f}% "
        f"({gap:+.1f} points, p = {_p(t['lstm_vs_teacher']['p_goal'])})."
    )
    row = t["lstm_vs_mlp"]
    above = row["goal_difference"] > 0 and row["p_goal"] < alpha
    out.append(
        f"- **The LSTM beats the memoryless MLP** (target: significantly above the unshuffled MLP): "
        f"{'holds' if above else 'does not hold'}: {lstm:.1f}% against {mlp:.1f}% "
        f"(p = {_p(row['p_goal'])}); against the shuffled MLP "
        f"{_goal(s, 'mlp_shuffled'):.1f}% (p = {_p(t['lstm_vs_mlp_shuffled']['p_goal'])})."
    )
    row = t["segmented_vs_episodic"]
    seg = _goal(s, "lstm_segmented")
    if row["p_goal"] >= alpha:
        verdict = "the difference is not significant"
    else:
        verdict = "it is significantly " + ("lower" if row["goal_difference"] < 0 else "higher")
    out.append(
        f"- **Segmented training comes second to episodic**: the segmented LSTM scores {seg:.1f}% "
        f"({100 * row['goal_difference']:+.1f} points against episodic, p = {_p(row['p_goal'])}); "
        f"{verdict}."
    )
    row = t["shuffled_vs_unshuffled"]
    better = row["goal_difference"] > 0 and row["p_goal"] < alpha
    out.append(
        f"- **Shuffling helps the MLP** (thesis: 38.8% against 32.2%): "
        f"{'holds' if better else 'does not hold'}: {_goal(s, 'mlp_shuffled'):.1f}% against {mlp:.1f}% "
        f"({100 * row['goal_difference']:+.1f} points, p = {_p(row['p_goal'])})."
    )
    gains = []
    for base in DAGGER_CHAINS:
        parts = []
        for i in range(1, rc.dagger_iterations + 1):
            row = t[f"{base}_dagger{i}_vs_base"]
            parts.append(f"{100 * row['goal_difference']:+.1f} (p = {_p(row['p_goal'])})")
            gains.append(row["goal_difference"] > 0 and row["p_goal"] < alpha)
        out.append(f"  - DAgger on {LABELS[base]}, goal points against iteration 0: {', '.join(parts)}.")
    differences = [
        t[f"{base}_dagger{i}_vs_base"]["goal_difference"]
        for base in DAGGER_CHAINS
        for i in range(1, rc.dagger_iterations + 1)
    ]
    above, significant = sum(d > 0 for d in differences), sum(gains)
    if significant == len(gains):
        verdict = "does not hold: every DAgger iteration is significantly better than its base"
    elif significant == 0:
        verdict = "holds: no DAgger iteration is significantly better than its base"
    else:
        verdict = "holds only in part"
    verdict += (
        f" ({above} of {len(differences)} iterations score more goals than their iteration 0, "
        f"{significant} significantly at the 5% level)"
    )
    out.insert(len(out) - len(DAGGER_CHAINS), f"- **DAgger gives no consistent gain**: {verdict}.")
    if rc.thesis_encoding:
        a, b = t["thesis_vs_typed_mlp"], t["thesis_vs_typed_lstm"]
        out.append(
            f"- The thesis's 6-output layout against the typed default: shuffled MLP "
            f"{100 * a['goal_difference']:+.1f} points (p = {_p(a['p_goal'])}), episodic LSTM "
            f"{100 * b['goal_difference']:+.1f} points (p = {_p(b['p_goal'])})."
        )
    return out


__all__ = ["LABELS", "THESIS", "from_results", "label", "report", "write", "write_figure"]
