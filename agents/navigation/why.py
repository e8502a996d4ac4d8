"""One direct-imitation run with chosen settings, for measuring why the CNN does or does not fit.

``python -m agents.navigation.why --task line --lr 1e-3 --history 0 3 6 9`` collects the memoryless
teacher's frames (the seeds of ``touchline reproduce navigation``'s imitation part with seed 1),
trains the thesis's CNN with RMSprop, records its learning curve on held-out frames, plays
``--eval-rounds`` rounds (the same rounds as the reproduce run) and writes everything to
``--out``/<name>.json (default docs/results/navigation/why). A run whose JSON exists with the same
settings is not repeated. docs/NAVIGATION.md, "Why the CNN did not fit", quotes these files.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import numpy as np
import torch

from agents.navigation.cnn import (
    CNNPolicy,
    checked_history,
    collect_demonstrations,
    evaluate_rooms,
    train_classifier,
)
from agents.navigation.networks import ThesisCNN

TASKS = ("flag", "object", "line", "disks")  #: the order of reproduce's seeds


def run_name(settings: dict) -> str:
    history = "-".join(str(o) for o in settings["history"])
    return f"{settings['task']}_lr{settings['lr']:g}_h{history}_f{settings['frames']}_e{settings['epochs']}"


def imitate(settings: dict, progress=print) -> dict:
    """Train and evaluate one CNN; returns the settings, curve, evaluation and CPU seconds."""
    task, history = settings["task"], checked_history(settings["history"])
    index = TASKS.index(task)
    start, cpu = time.perf_counter(), time.process_time()
    teacher = {"memoryless": True, "downsample": 2, "history": history}
    frames, actions = collect_demonstrations(task, settings["frames"], seed=100 + index, **teacher)
    held_out = collect_demonstrations(task, settings["held_out_frames"], seed=150 + index, **teacher)
    torch.manual_seed(3)
    model = ThesisCNN(45, 60, channels=len(history))
    curve = train_classifier(
        model,
        frames,
        actions,
        epochs=settings["epochs"],
        seed=3,
        lr=settings["lr"],
        held_out=held_out,
        progress=lambda e: progress(f"epoch {e} ({time.process_time() - cpu:.0f} s CPU)"),
    )
    policy = CNNPolicy(model, downsample=2, history=history)
    agent = evaluate_rooms(
        task, policy.act_frames, rounds=settings["eval_rounds"], seed=10_000 + 100 + index, history=history
    )
    return {
        "settings": settings,
        "curve": dataclasses.asdict(curve),
        "agent": agent,
        "class_balance": np.bincount(actions, minlength=3).tolist(),
        "seconds": time.perf_counter() - start,
        "cpu_seconds": time.process_time() - cpu,
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m agents.navigation.why", description=__doc__.split("\n\n")[0])
    parser.add_argument("--task", choices=TASKS, required=True)
    parser.add_argument("--lr", type=float, default=2e-4, help="RMSprop learning rate (reproduce's default 2e-4)")
    parser.add_argument("--epochs", type=int, default=5)
    parser.add_argument("--frames", type=int, default=4000, help="teacher frames")
    parser.add_argument("--held-out-frames", type=int, default=1000, help="teacher frames of other rounds")
    parser.add_argument("--history", type=int, nargs="+", default=[0], help="frame offsets the CNN sees")
    parser.add_argument("--eval-rounds", type=int, default=100)
    parser.add_argument("--out", default="docs/results/navigation/why")
    args = parser.parse_args(argv)
    settings = {
        "task": args.task,
        "lr": args.lr,
        "epochs": args.epochs,
        "frames": args.frames,
        "held_out_frames": args.held_out_frames,
        "history": list(checked_history(args.history)),
        "eval_rounds": args.eval_rounds,
    }
    path = Path(args.out) / (run_name(settings) + ".json")
    if path.exists() and json.loads(path.read_text())["settings"] == settings:
        print(f"{path} exists with these settings")
        return
    torch.set_num_threads(1)
    result = imitate(settings)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(result, indent=1, default=float))
    c = result["curve"]
    print(
        f"{path}: train accuracy {c['accuracy'][-1]:.3f}, held-out {c['held_out_accuracy'][-1]:.3f}, "
        f"success {result['agent']['success']:.3f}, disks {result['agent']['disks']}, "
        f"{result['cpu_seconds']:.0f} s CPU"
    )


if __name__ == "__main__":
    main()
