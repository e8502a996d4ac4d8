"""The results page of the navigation experiments: docs/results/navigation.md and its plots, written
from the results of ``agents.navigation.reproduce.run`` (its ``results.json``), with the thesis's
figures beside ours and a discussion of which of its claims hold."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

from agents.navigation.reproduce import ROOM_TASKS, Config

TASK_TITLES = {"flag": "reach the flag", "object": "reach object", "line": "follow the line", "disks": "eat all disks"}
#: the thesis's figures (docs/REFERENCES.md): success rates of the CNN and of DQN per room task;
#: disks eaten in 1000 rounds
THESIS_IMITATION = {"flag": 0.962, "object": 0.531, "line": 0.407, "disks": 1051}
THESIS_TEACHER_DISKS = 1073
THESIS_DQN = {"flag": 0.064, "object": 0.060, "line": 0.0, "disks": 51}


def from_results(path, out: str | None = None) -> Path:
    """Write the page (``out``, default: the run's own ``out``) and its plots from the
    ``results.json`` of a run, with that run's configuration; runs nothing. Returns the page."""
    raw = json.loads(Path(path).read_text())
    stored = {k: tuple(v) if isinstance(v, list) else v for k, v in raw["config"].items()}
    if out is not None:
        stored["out"] = out
    cfg = Config(**{k: v for k, v in stored.items() if k in {f.name for f in dataclasses.fields(Config)}})
    grids = {int(k): v for k, v in raw["grids"].items()}
    page = Path(cfg.out)
    (page.parent / "navigation").mkdir(parents=True, exist_ok=True)
    plots(page.parent / "navigation", raw["imitation"], raw["active"], raw["room_dqn"], grids, cfg)
    curve_plot(page.parent / "navigation", raw["imitation"], raw.get("old_teacher"))
    write_page(page, cfg, raw, grids)
    return page


def curve_plot(out_dir: Path, imit: dict, old: dict | None) -> None:
    """Train and held-out accuracy per epoch of every CNN (and of the old flag teacher's)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = {TASK_TITLES[t]: imit[t]["curve"] for t in ROOM_TASKS}
    if old is not None:
        runs["reach the flag, old teacher"] = old["curve"]
    fig, ax = plt.subplots(figsize=(7, 3.8))
    for i, (label, curve) in enumerate(runs.items()):
        epochs = np.arange(1, len(curve["accuracy"]) + 1)
        ax.plot(epochs, curve["accuracy"], "-", color=f"C{i}", label=f"{label}: train")
        if curve["held_out_accuracy"]:
            ax.plot(epochs, curve["held_out_accuracy"], "--", color=f"C{i}", label=f"{label}: held out")
    ax.set_xlabel("epoch")
    ax.set_ylabel("accuracy against the teacher")
    ax.set_ylim(0.3, 1.0)
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(out_dir / "curves.png", dpi=110)
    plt.close(fig)


def plots(out_dir: Path, imit: dict, active: dict, dqn: dict, grids: dict, cfg: Config) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = [t for t in ROOM_TASKS if t != "disks"]
    x = np.arange(len(tasks))
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.bar(x - 0.3, [imit[t]["teacher"]["success"] for t in tasks], 0.2, label="teacher (ours)")
    ax.bar(x - 0.1, [imit[t]["agent"]["success"] for t in tasks], 0.2, label="CNN imitation (ours)")
    ax.bar(x + 0.1, [THESIS_IMITATION[t] for t in tasks], 0.2, label="CNN imitation (thesis)")
    if dqn is not None:
        ax.bar(x + 0.3, [dqn[t]["success"] for t in tasks], 0.2, label="DQN (ours)")
    ax.set_xticks(x, [TASK_TITLES[t] for t in tasks])
    ax.set_ylabel("success rate")
    ax.set_ylim(0, 1.05)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out_dir / "rooms.png", dpi=110)
    plt.close(fig)

    history = active["history"]
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot([h["queries"] for h in history], [h["success"] for h in history], "o-", label="active imitation")
    ax.axhline(
        imit["line"]["agent"]["success"], color="grey", ls="--", label=f"direct imitation, {cfg.demo_frames} frames"
    )
    ax.set_xlabel("teacher queries (on top of the initial frames)")
    ax.set_ylabel("follow the line: success")
    ax.set_ylim(0, 1.05)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out_dir / "active.png", dpi=110)
    plt.close(fig)

    sizes = list(grids)
    if not sizes:
        return
    fig, axes = plt.subplots(1, len(sizes), figsize=(4 * len(sizes), 3.3), squeeze=False)
    for ax, size in zip(axes[0], sizes, strict=True):
        for label, run in grids[size]["runs"].items():
            epochs = np.arange(1, len(run["scores"]) + 1) * cfg.grid_epoch_steps
            ax.plot(epochs, run["scores"], label=label)
        ax.set_title(f"{size} x {size}: fixed vs adaptive target update")
        ax.set_xlabel("training steps")
        ax.set_ylabel("score (successful test rounds)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out_dir / "grid_target_update.png", dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(1, len(sizes), figsize=(4 * len(sizes), 3.3), squeeze=False)
    for ax, size in zip(axes[0], sizes, strict=True):
        for label, run in grids[size]["shaping"].items():
            if run is None:
                continue
            epochs = np.arange(1, len(run["scores"]) + 1) * cfg.grid_epoch_steps
            ax.plot(epochs, run["scores"], ls="-" if "shaped" in label else "--", label=label)
        ax.set_title(f"{size} x {size}: with and without shaping")
        ax.set_xlabel("training steps")
        ax.set_ylabel("score (successful test rounds)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out_dir / "grid_shaping.png", dpi=110)
    plt.close(fig)


def percent(x: float) -> str:
    return f"{100 * x:.1f}%"


def wilson(rate: float, n: int, z: float = 1.96) -> tuple[float, float]:
    """The 95% Wilson score interval of a success rate over ``n`` rounds."""
    centre = (rate + z * z / (2 * n)) / (1 + z * z / n)
    half = z * ((rate * (1 - rate) / n + z * z / (4 * n * n)) ** 0.5) / (1 + z * z / n)
    return centre - half, centre + half


def with_interval(rate: float, n: int) -> str:
    low, high = wilson(rate, n)
    return f"{percent(rate)} ({100 * low:.0f}-{100 * high:.0f})"


def command(cfg: Config) -> str:
    """The command line that reruns ``cfg`` (the flags that differ from the defaults)."""
    flags = []
    for f in dataclasses.fields(Config):
        value = getattr(cfg, f.name)
        if f.name in ("out", "work_dir") or value == f.default:
            continue
        flag = "--" + f.name.replace("_", "-")
        if isinstance(value, bool):
            flags.append(flag if value else "--no-" + f.name.replace("_", "-"))
        elif isinstance(value, tuple):
            flags.append(f"{flag} {' '.join(str(v) for v in value)}")
        else:
            flags.append(f"{flag} {value}")
    return " ".join(["touchline reproduce navigation", *flags])


def teacher_label(settings: dict) -> str:
    kind = "memoryless (acts on what is in view)" if settings["memoryless"] else "oracle (knows where targets are)"
    return f"{kind}, walks within {settings['aim_tolerance_deg']:g} degrees"


def tally(values: list[int]) -> str:
    return " / ".join(str(v) for v in values)


def balance(counts: list[int]) -> str:
    return " / ".join(f"{100 * c / sum(counts):.0f}%" for c in counts)


def why_section(cfg: Config, raw: dict, rel: Path) -> list[str]:
    """Why the CNN did not fit its teacher in the first runs, measured."""
    imit, old = raw["imitation"], raw.get("old_teacher")
    L = ["## Why the CNN did not fit its teacher\n"]
    L.append(
        "The first runs trained on the oracle teacher walking within 1.5 degrees of its aim and reached a "
        "training cross-entropy of 0.53-0.82 (ln 3 = 1.10 is chance). The causes, measured:\n"
    )
    L.append(
        "- *A lag between frame and label*: none. Each stored frame is rendered before the step whose teacher "
        "action it is paired with (tests/test_nav_agents.py, `test_demonstration_frames_are_the_frames_the_"
        "teacher_acted_on`, replays the actions and compares the frames).\n"
        "- *Input scaling*: frames enter the CNN as grey levels / 255, in [0, 1]; the same scaling fits well "
        "once the labels are a function of the frame (below), so it is not the cause.\n"
        "- *Class balance* of the demonstrations (forward / left / right): "
        + "; ".join(f"{TASK_TITLES[t]} {balance(imit[t]['class_balance'])}" for t in ROOM_TASKS)
        + ". A rare class here is a turn the teacher seldom needs (the memoryless teacher searches turning left, "
        "and after a turn its aim lies inside the band), not a defect of the data; class weights were not tried.\n"
    )
    rows = raw.get("aliasing", {}).get("rows", [])
    if rows:
        L.append(
            "- *Aliased frames: the teacher's action is not a function of the picture.* On reach the flag the "
            "teacher's action depends only on the flag's bearing (and, out of view, on where the flag is). The "
            f"table plays the flag teacher for {cfg.aliasing_rounds} rounds and groups its frames by the flag's "
            "column in the CNN's input (or 'not in view'): the best accuracy any classifier can reach from the "
            "column, the share of frames in columns where no action has 90% of the column, and the share with "
            "the flag out of view.\n"
        )
        L.append("| teacher | input | frames | best accuracy from the column | frames in mixed columns | out of view |")
        L.append("|---|---|---|---|---|---|")
        for r in rows:
            L.append(
                f"| {teacher_label(r)} | {120 // r['downsample']}x{90 // r['downsample']} | {r['frames']} | "
                f"{percent(r['bound'])} | {percent(r['mixed'])} | {percent(r['out_of_view'])} |"
            )
        L.append(
            "\nTwo defects of the old teacher show. (1) Walking within 1.5 degrees, half a turn, it zig-zags along "
            "the edge of its band (a few steps forward, one turn, and again), so a large share of its frames sit "
            "in the two columns at the band's edges with forward and turn about equally often: a 60-pixel column "
            "is 1.17 degrees, and the picture cannot tell them apart. A network that errs there can fall into a "
            "two-cycle: a left turn carries the flag from the left edge of the band past the right edge, where it "
            "turns right. (2) With the flag out of view the oracle turns the short way, which the frame does not "
            "show (about 60/40 left/right). The thesis's teachers of reach the flag and reach object also used "
            "memory (active imitation did not help there, it says, because of that). The fix: the teacher walks "
            "within one turn (3 degrees: a turn always lands inside the band, and an error at its edge cannot "
            "cycle), and the demonstrations come from the memoryless teacher, which turns left while its aim is "
            "out of view: its action is a function of the frame except at the band's edges.\n"
        )
    blind = raw.get("line_blind")
    if blind is not None:
        L.append(
            "- *Follow the line: frames that show no line.* The camera looks level from 0.5 m, so the nearest "
            f"floor it sees is {blind['nearest_floor']:.2f} m ahead; the agent stands on a line 0.3 m wide and "
            "fails 0.3 m from it. Of the line teacher's "
            f"{blind['frames']} frames ({max(1, cfg.aliasing_rounds // 10)} rounds), {percent(blind['blind'])} show "
            f"no line at all (the last 0.9 m before a corner, and turning at a corner towards a segment out of "
            f"view), and there the teacher goes forward / left / right {balance(blind['blind_actions'])}: whether "
            "and which way to turn is not in the picture. No network deciding from the current frame can learn "
            "those frames; memory of the last frames (a frame stack reaching back past the 0.9 m of blind walk) "
            'is needed. This run\'s CNN sees one frame; docs/NAVIGATION.md, "Why the CNN did not fit", measures '
            "a stack of frames and a larger learning rate.\n"
        )
    items = raw.get("visibility", {}).get("rows", [])
    if items:
        L.append(
            "- *Every task: frames that show none of its items.* Each frame of the teacher's rounds is rendered "
            "again without the task's items (flag, trophy and decoy, line, disks) and compared with the frame "
            f"the CNN gets ({120 // cfg.downsample}x{90 // cfg.downsample}); equal means the frame shows none. A "
            "frame -> action map must answer one action in all of them, so the best accuracy any classifier can "
            "reach is that of answering the teacher's most frequent action there and every other frame right. "
            "'Aim not drawn': frames in which the teacher steers at the flag, the trophy or the disk it chose "
            "while that item is not in the frame (`diagnostics.item_visibility`).\n"
        )
        L.append(
            "| task | teacher | rounds | frames | showing no item | teacher there (F / L / R) | best accuracy | "
            "aim not drawn | teacher there (F / L / R) |"
        )
        L.append("|---|---|---|---|---|---|---|---|---|")
        for r in items:
            kind = "memoryless" if r["memoryless"] else "oracle"
            L.append(
                f"| {TASK_TITLES[r['task']]} | {kind} | {r['rounds']} | {r['frames']} | {percent(r['blank'])} | "
                f"{tally(r['blank_actions'])} | {percent(r['bound'])} | {percent(r['aim_hidden'])} | "
                f"{tally(r['aim_hidden_actions'])} |"
            )
        L.append("")
    if old is not None:
        L.append(
            f"Both teachers on reach the flag, with the same frames per task ({cfg.demo_frames}), epochs, seeds and "
            f"evaluation rounds ({cfg.eval_rounds}):\n"
        )
        L.append(
            "| teacher | training cross-entropy | training accuracy | held-out cross-entropy | held-out accuracy "
            "| CNN success |"
        )
        L.append("|---|---|---|---|---|---|")
        for run in (old, imit["flag"]):
            c = run["curve"]
            L.append(
                f"| {teacher_label(run['teacher_settings'])} | {c['loss'][-1]:.2f} | {percent(c['accuracy'][-1])} | "
                f"{c['held_out_loss'][-1]:.2f} | {percent(c['held_out_accuracy'][-1])} | "
                f"{percent(run['agent']['success'])} |"
            )
        L.append("")
    L.append(
        f"![learning curves]({rel.name}/curves.png)\n\nTraining accuracy (over each epoch's batches) and held-out "
        f"accuracy (after each epoch, on {cfg.held_out_frames} teacher frames of other rounds) of every CNN of "
        "this run.\n"
    )
    return L


def write_page(path: Path, cfg: Config, raw: dict, grids: dict) -> None:
    imit, active, dqn = raw["imitation"], raw["active"], raw["room_dqn"]
    seconds, cpu_seconds = raw["seconds"], raw["cpu_seconds"]
    total = sum(seconds.values())
    rel = path.parent / "navigation"
    L = []
    L.append("# Navigation: the thesis's pixel agents on Touchline's arenas\n")
    L.append(
        f"Generated by `{command(cfg)}` (every number below comes from that run; "
        "the thesis's figures are quoted beside ours). Arenas: docs/NAVIGATION.md.\n"
    )
    L.append("## Budget\n")
    L.append("| quantity | thesis | this run |\n|---|---|---|")
    L.append(f"| teacher frames per room task | 20,000 | {cfg.demo_frames} |")
    demo = {"memoryless": cfg.demo_teacher == "memoryless", "aim_tolerance_deg": cfg.aim_tolerance_deg}
    L.append(f"| teacher of the demonstrations | uses memory on reach the flag and object | {teacher_label(demo)} |")
    L.append(f"| CNN epochs | not stated | {cfg.cnn_epochs} (RMSprop, lr {cfg.cnn_lr}) |")
    L.append(
        f"| CNN input | 120x90 | {120 // cfg.downsample}x{90 // cfg.downsample} "
        f"({cfg.downsample}x{cfg.downsample} block average of the 120x90 frame) |"
    )
    L.append(f"| evaluation rounds per room task | 1000 | {cfg.eval_rounds} (DQN: {cfg.room_dqn_eval_rounds}) |")
    if cfg.dqn:
        L.append(f"| DQN training on rooms | 100 epochs | {cfg.room_dqn_steps} steps per task |")
        L.append(
            "| DQN training on grids | 1000 epochs x 2500 steps | "
            + ", ".join(f"{s}x{s}: {n} steps" for s, n in zip(cfg.grid_sizes, cfg.grid_steps, strict=True))
            + f"; a greedy test round every {cfg.grid_epoch_steps} steps |"
        )
    else:
        L.append("| DQN training | rooms: 100 epochs; grids: 1000 epochs x 2500 steps | not run (`--no-dqn`) |")
    cpu = sum(cpu_seconds.values())
    L.append(
        f"| time of this run | | {cpu / 60:.1f} min CPU, {total / 60:.1f} min wall summed over the parts "
        "(one torch thread each, on a 2-core machine shared with other work) |\n"
    )
    L.append("CPU seconds per part: " + ", ".join(f"{k} {v:.0f}" for k, v in cpu_seconds.items()) + ".\n")
    L.extend(why_section(cfg, raw, rel))

    L.append("## Direct imitation on the rooms\n")
    L.append(f"![rooms]({rel.name}/rooms.png)\n")
    L.append("| task | teacher (ours) | CNN imitation (ours) | CNN imitation (thesis) | DQN (ours) | DQN (thesis) |")
    L.append("|---|---|---|---|---|---|")
    for t in ROOM_TASKS:
        if t == "disks":
            per = cfg.eval_rounds
            L.append(
                f"| {TASK_TITLES[t]} (disks eaten in {per} rounds) | {imit[t]['teacher']['disks']} | "
                f"{imit[t]['agent']['disks']} | "
                f"{THESIS_IMITATION[t]} in 1000 rounds (teacher {THESIS_TEACHER_DISKS}) | "
                + (f"{dqn[t]['disks']} in {cfg.room_dqn_eval_rounds}" if dqn else "not run")
                + f" | {THESIS_DQN[t]} in 1000 |"
            )
        else:
            L.append(
                f"| {TASK_TITLES[t]} | {percent(imit[t]['teacher']['success'])} | "
                f"{with_interval(imit[t]['agent']['success'], cfg.eval_rounds)} | "
                f"{percent(THESIS_IMITATION[t])} | {percent(dqn[t]['success']) if dqn else 'not run'} | "
                f"{percent(THESIS_DQN[t])} |"
            )
    L.append("")
    outcomes = "; ".join(f"{TASK_TITLES[t]}: {imit[t]['agent']['outcomes']}" for t in ROOM_TASKS)
    L.append(
        f"In brackets: 95% Wilson intervals over the {cfg.eval_rounds} rounds. "
        f"Outcomes of the CNN's rounds: {outcomes}.\n"
    )
    final = ", ".join(
        f"{TASK_TITLES[t]} {imit[t]['curve']['loss'][-1]:.2f} / {imit[t]['curve']['held_out_loss'][-1]:.2f}"
        for t in ROOM_TASKS
    )
    L.append(f"Cross-entropy after the last epoch, training / held out: {final} (ln 3 = 1.10 is chance).\n")

    L.append("## Active imitation on follow the line\n")
    L.append(f"![active]({rel.name}/active.png)\n")
    L.append(
        "| iteration | teacher queries so far | training samples | frames played | success |\n|---|---|---|---|---|"
    )
    for i, h in enumerate(active["history"]):
        L.append(f"| {i} | {h['queries']} | {h['samples']} | {h['played']} | {percent(h['success'])} |")
    L.append(
        f"\nStart: the direct-imitation network and its {cfg.demo_frames} teacher frames; "
        f"each iteration plays {cfg.active_rounds} rounds, "
        f"querying the teacher when the entropy of the CNN's action distribution exceeds {cfg.active_threshold} nats, "
        f"then retrains {cfg.active_epochs} epochs on the augmented set.\n"
    )

    L.append("## DQN on the grids\n")
    if not grids:
        L.append("Not run (`--no-dqn`).\n")
    else:
        L.append(f"![target update]({rel.name}/grid_target_update.png)\n")
        L.append(f"![shaping]({rel.name}/grid_shaping.png)\n")
        L.append("Final score (successful greedy test rounds) of each run:\n")
        L.append("| grid | run | final score | test rounds | target copies |\n|---|---|---|---|---|")
        for size, g in grids.items():
            for label, run in {
                **g["runs"],
                **{k: v for k, v in g["shaping"].items() if "plain, epsilon 1.0" != k},
            }.items():
                L.append(
                    f"| {size}x{size} | {label} | {run['scores'][-1]} | {len(run['scores'])} | "
                    f"{run['target_updates']} |"
                )
        L.append(
            f"\nShaping runs use the fixed period {min(cfg.grid_periods)}; "
            f"`plain, epsilon 1.0` is the `fixed {min(cfg.grid_periods)}` run. "
            f"The potential network was fitted on {cfg.shaping_trajectories} teacher trajectories "
            "from random start cells.\n"
        )

    L.append("## Which claims of the thesis hold here\n")
    L.extend(claims(cfg, imit, active, dqn, grids))
    path.write_text("\n".join(L) + "\n")


def _claim(text: str, rows: list[tuple[int, float, float]], a_label: str, b_label: str) -> str:
    """One claim line: it holds when the first score beats the second on every grid size."""
    holds = all(a > b for _, a, b in rows)
    cases = "; ".join(f"{size}x{size}: {a_label} {a} vs {b_label} {b}" for size, a, b in rows)
    return f"- *{text}*: {'holds' if holds else 'does not hold'} ({cases})."


def claims(cfg: Config, imit: dict, active: dict, dqn: dict, grids: dict) -> list[str]:
    out = []
    order = sorted(("flag", "object", "line"), key=lambda t: -imit[t]["agent"]["success"])
    thesis_order = ["flag", "object", "line"]
    out.append(
        "- *Direct imitation solves reach the flag best, then reach object, then follow the line* "
        "(thesis 96.2 / 53.1 / 40.7%): "
        f"our order is {' > '.join(TASK_TITLES[t] for t in order)} "
        f"({' / '.join(percent(imit[t]['agent']['success']) for t in order)}); "
        + ("the order holds." if order == thesis_order else "the order does not hold.")
    )
    ratio = imit["disks"]["agent"]["disks"] / max(1, imit["disks"]["teacher"]["disks"])
    out.append(
        "- *Imitation eats nearly as many disks as the teacher* (thesis 1051 vs 1073, 98%): "
        f"ours {imit['disks']['agent']['disks']} "
        f"vs {imit['disks']['teacher']['disks']} ({100 * ratio:.0f}%); "
        + ("holds." if ratio >= 0.9 else "does not hold at our budget.")
    )
    h = active["history"]
    gain = h[-1]["success"] - h[0]["success"]
    out.append(
        f"- *Active imitation improves follow the line markedly with few samples*: from {percent(h[0]['success'])} to "
        f"{percent(h[-1]['success'])} with {h[-1]['queries']} queries (direct imitation with {cfg.demo_frames} frames: "
        f"{percent(imit['line']['agent']['success'])}); "
        + ("holds." if gain >= 0.1 else "not shown by our run (the gain is under 10 points).")
    )
    if dqn is None or not grids:
        return out
    better = all(imit[t]["agent"]["success"] >= dqn[t]["success"] for t in ("flag", "object", "line")) and (
        imit["disks"]["agent"]["disks"] / cfg.eval_rounds >= dqn["disks"]["disks"] / cfg.room_dqn_eval_rounds
    )
    out.append(
        "- *DQN from pixels is far below direct imitation on the rooms*: "
        + ("holds on every task" if better else "does not hold on every task")
        + f" (DQN: {', '.join(percent(dqn[t]['success']) for t in ('flag', 'object', 'line'))}; our DQN had "
        f"{cfg.room_dqn_steps} steps per task, far less than the thesis's 100 epochs)."
    )
    adaptive_wins, shaping_wins, shaping_low_eps = [], [], []
    for size, g in grids.items():
        fixed = [r["scores"][-1] for k, r in g["runs"].items() if k.startswith("fixed")]
        adaptive_wins.append((size, g["runs"]["adaptive 0.02"]["scores"][-1], max(fixed)))
        s = g["shaping"]
        if s["plain, epsilon 1.0"] is not None:
            shaping_wins.append((size, s["shaped, epsilon 1.0"]["scores"][-1], s["plain, epsilon 1.0"]["scores"][-1]))
        shaping_low_eps.append((size, s["shaped, epsilon 0.4"]["scores"][-1], s["plain, epsilon 0.4"]["scores"][-1]))
    out.append(_claim("The adaptive target update beats every fixed period", adaptive_wins, "adaptive", "best fixed"))
    out.append(_claim("Shaping from demonstrations learns faster", shaping_wins, "shaped", "plain"))
    out.append(
        _claim("Shaping helps most with little exploration (initial epsilon 0.4)", shaping_low_eps, "shaped", "plain")
    )
    big = max(grids)
    learned_big = max(r["scores"][-1] for r in grids[big]["runs"].values())
    small = min(grids)
    learned_small = max(r["scores"][-1] for r in grids[small]["runs"].values())
    out.append(
        f"- *DQN learns {small}x{small} but struggles on {big}x{big}*: best score {learned_small} on {small}x{small}, "
        f"{learned_big} on {big}x{big}; " + ("holds." if learned_small > learned_big else "does not hold.")
    )
    out.append(
        "\nThe grid runs are about 1/1000 of the thesis's training, so the curves show the start of learning only; "
        "a fixed period at least as long as a run never copies the network within it, so one run stands for all "
        "such periods."
    )
    return out


__all__ = ["THESIS_DQN", "THESIS_IMITATION", "THESIS_TEACHER_DISKS", "from_results", "plots", "write_page"]
