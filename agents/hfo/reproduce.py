"""The thesis's HFO imitation experiment (docs/REFERENCES.md), reproduced on Touchline: the pipeline.

Steps, each cached under ``work_dir`` so that an interrupted run resumes where it stopped:
1. record ``samples`` teacher demonstrations (1v1 against the goalie, noise on);
2. train the MLP (recording order), the MLP shuffled, the LSTM episodic and the LSTM segmented;
   with ``thesis_encoding`` also the shuffled MLP and the episodic LSTM with the thesis's 6 outputs;
3. DAgger, ``dagger_iterations`` iterations of ``dagger_samples`` teacher-labelled samples each, on
   the MLP shuffled, the MLP not shuffled and the LSTM episodic;
4. evaluate every method (and the teacher) on exactly ``trials`` fresh trials (``eval_seed``), and
   test the comparisons the page discusses.

``run`` returns the results and keeps them in ``work_dir/results.json``; ``agents.hfo.page`` writes
the Markdown page and the bar chart from them, ``agents.hfo.zoo`` trains the default tournament's
agents with the same steps. ``touchline reproduce hfo`` runs it all.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import torch

from agents.hfo import dagger
from agents.hfo.data import Demonstrations, load
from agents.hfo.evaluate import compare, evaluate
from agents.hfo.policy import load_policy
from agents.hfo.rollout import collect
from agents.hfo.train import TrainConfig, train
from sim.hfo import HFOConfig
from sim.params import ConfigError


@dataclass(frozen=True)
class ReproduceConfig:
    """Sizes and seeds of the reproduction (the defaults are the thesis's sizes)."""

    work_dir: str = field(default="runs/reproduce", metadata={"help": "cache of data, checkpoints and evaluations"})
    report: str = field(default="docs/results/hfo_imitation.md", metadata={"help": "the results page to write"})
    figure: str = field(default="docs/results/hfo_imitation.png", metadata={"help": "its bar chart"})
    samples: int = field(default=20000, metadata={"help": "teacher demonstrations"})
    dagger_iterations: int = field(default=3, metadata={"help": "DAgger iterations per chain"})
    dagger_samples: int = field(default=5000, metadata={"help": "teacher-labelled samples added per DAgger iteration"})
    beta_decay: float = field(default=0.5, metadata={"help": "DAgger's beta at iteration i is beta_decay ** i"})
    trials: int = field(default=1000, metadata={"help": "evaluation trials per method"})
    demo_seed: int = field(default=101, metadata={"help": "HFO seed of the demonstrations"})
    dagger_seed: int = field(
        default=2000, metadata={"help": "HFO seed of DAgger iteration i: dagger_seed + 100 * chain + i"}
    )
    eval_seed: int = field(
        default=9001, metadata={"help": "HFO seed of the evaluation trials (none of them trained on)"}
    )
    train_seed: int = field(default=0, metadata={"help": "seed of the network initialisations and batch orders"})
    max_epochs: int = field(default=200, metadata={"help": "most training epochs per model"})
    patience: int = field(default=10, metadata={"help": "early stopping: epochs without a better validation loss"})
    lr_decay_patience: int = field(
        default=3, metadata={"help": "halve the step size after this many epochs without improvement"}
    )
    parameter_weight: float = field(
        default=10.0, metadata={"help": "typed encoding: weight of the regressed parameters"}
    )
    time_limit: float = field(default=300.0, metadata={"help": "seconds per model"})
    thesis_encoding: bool = field(
        default=True, metadata={"help": "also train two models with the thesis's 6-output layout"}
    )


# -- the methods -----------------------------------------------------------------------------------------
def method_configs(rc: ReproduceConfig) -> dict[str, TrainConfig]:
    common = {
        "max_epochs": rc.max_epochs,
        "patience": rc.patience,
        "time_limit": rc.time_limit,
        "seed": rc.train_seed,
        "learning_rate": 1e-3,
        "lr_decay_patience": rc.lr_decay_patience,
        "parameter_weight": rc.parameter_weight,
    }
    configs = {
        "mlp": TrainConfig(name="mlp", model="mlp", sequences="samples", shuffle=False, batch_size=64, **common),
        "mlp_shuffled": TrainConfig(
            name="mlp_shuffled", model="mlp", sequences="samples", shuffle=True, batch_size=64, **common
        ),
        "lstm_episodic": TrainConfig(name="lstm_episodic", model="lstm", sequences="episodic", batch_size=8, **common),
        "lstm_segmented": TrainConfig(
            name="lstm_segmented", model="lstm", sequences="segmented", batch_size=8, segment_length=80, **common
        ),
    }
    if rc.thesis_encoding:
        configs["mlp_shuffled_thesis"] = configs["mlp_shuffled"].replace(name="mlp_shuffled_thesis", encoding="thesis")
        configs["lstm_episodic_thesis"] = configs["lstm_episodic"].replace(
            name="lstm_episodic_thesis", encoding="thesis"
        )
    return configs


DAGGER_CHAINS = ("mlp_shuffled", "mlp", "lstm_episodic")


# -- caching helpers -----------------------------------------------------------------------------------
def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()[:16]


_SETTINGS = (bool, int, float, str, tuple)


def policy_signature(policy) -> str:
    """A policy's class and its settings (public attributes of plain types, the class's and the
    instance's): cached demonstrations are reused only while teacher and goalie are the same."""
    cls, settings = type(policy), {}
    for scope in [*(vars(c) for c in reversed(cls.__mro__)), vars(policy)]:
        settings.update({k: v for k, v in scope.items() if not k.startswith("_") and isinstance(v, _SETTINGS)})
    return f"{cls.__module__}.{cls.__qualname__}{sorted(settings.items())}"


def demonstrations(rc: ReproduceConfig, teacher, goalie, log=print) -> tuple[Demonstrations, float]:
    directory = Path(rc.work_dir) / "data" / "teacher"
    hfo = HFOConfig(offense=1, defense=1, seed=rc.demo_seed)
    players = {"teacher": policy_signature(teacher), "goalie": policy_signature(goalie)}
    try:
        data = load(directory)
        same = all(data.meta.get(role) == signature for role, signature in players.items())
        if len(data) == rc.samples and data.meta.get("seed") == rc.demo_seed and same:
            return data, float(data.meta.get("seconds", 0.0))
        if len(data) == rc.samples and not same:
            log(f"the teacher or goalie changed since {directory} was recorded: recording again")
    except ConfigError:
        pass
    started = time.perf_counter()
    data = collect(hfo, [teacher, goalie], rc.samples)
    seconds = time.perf_counter() - started
    data.meta.update(players)
    data.meta["seconds"] = round(seconds, 2)
    data.save(directory)
    log(f"recorded {len(data)} teacher samples ({data.num_trials} trials) in {seconds:.1f} s")
    return data, seconds


def trained(cfg: TrainConfig, data: Demonstrations, out: Path, log=print):
    """Train ``cfg`` on ``data`` unless ``out`` already holds that finished run."""
    if out.is_file():
        try:
            result = dagger.result_from_checkpoint(out)
            if result.header.get("train") == {
                **asdict(cfg),
                "hidden": list(cfg.hidden),
                "out": str(out),
            } and result.header.get("data", {}).get("samples") == len(data):
                return result
        except ConfigError:
            pass
    result = train(cfg.replace(out=str(out)), data, out=out, progress=True)
    log(
        f"trained {cfg.name}: {result.epochs} epochs ({result.stopped}), best at {result.best_epoch}, "
        f"{result.seconds:.1f} s"
    )
    return result


def _evaluated(name: str, policy, goalie, rc: ReproduceConfig, key: str, log=print) -> dict:
    path = Path(rc.work_dir) / "eval" / f"{name}.json"
    if path.is_file():
        stored = json.loads(path.read_text())
        if stored.get("key") == key and stored.get("trials") == rc.trials and stored.get("seed") == rc.eval_seed:
            return stored
    config = HFOConfig(offense=1, defense=1, trials=rc.trials, seed=rc.eval_seed)
    summary = evaluate(policy, [goalie], config)
    records = summary.pop("records")
    if len(records) != rc.trials:
        raise RuntimeError(f"{name}: evaluation played {len(records)} trials, asked for {rc.trials}")
    summary.update({"key": key, "name": name})
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(summary, indent=2))
    log(f"evaluated {name}: goal {100 * summary['outcomes']['GOAL']['rate']:.1f}% in {summary['seconds']:.1f} s")
    return summary


# -- the run --------------------------------------------------------------------------------------------------
def run(rc: ReproduceConfig, *, teacher=None, goalie=None, log=print) -> dict:
    """Run (or resume) every step; returns the results, also written to ``work_dir/results.json``
    (``agents.hfo.page.write`` turns them into the page)."""
    if teacher is None or goalie is None:
        import teachers  # the teacher records and labels the data; the goalie is the opponent

        teacher = teacher or teachers.make("teacher")
        goalie = goalie or teachers.make("goalie")
    torch.set_num_threads(1)
    started = time.perf_counter()
    models = Path(rc.work_dir) / "models"
    data, record_seconds = demonstrations(rc, teacher, goalie, log)
    configs = method_configs(rc)
    results, training = {}, {}
    for name, cfg in configs.items():
        results[name] = trained(cfg, data, models / f"{name}.pt", log)
        training[name] = results[name].header["metrics"]
    hfo = HFOConfig(offense=1, defense=1)
    schedule = dagger.ExponentialBeta(rc.beta_decay)
    for chain, base in enumerate(DAGGER_CHAINS):
        steps = dagger.run(
            configs[base].replace(out=str(models / f"{base}.pt")),
            results[base],
            data,
            teacher,
            [goalie],
            hfo,
            iterations=rc.dagger_iterations,
            samples=rc.dagger_samples,
            seed=rc.dagger_seed + 100 * chain,
            schedule=schedule,
            out_dir=models,
            reuse=True,
            on_iteration=lambda step: log(
                f"DAgger {step.result.header['name']}: beta {step.beta:.3f},"
                f" {step.total} samples, {step.result.seconds:.1f} s"
            ),
        )
        for step in steps:
            name = f"{base}_dagger{step.iteration}"
            training[name] = {**step.result.header["metrics"], "beta": step.beta, "total_samples": step.total}
    train_seconds = time.perf_counter() - started
    order = ["teacher"]
    for base in ("mlp_shuffled", "mlp", "lstm_episodic"):
        order += [base] + [f"{base}_dagger{i}" for i in range(1, rc.dagger_iterations + 1)]
    order += ["lstm_segmented"] + [name for name in configs if name.endswith("_thesis")]
    summaries = {}
    for name in order:
        if name == "teacher":
            policy, key = teacher, "teacher"
        else:
            path = models / f"{name}.pt"
            policy, key = load_policy(path, name=name), _digest(path)
        summaries[name] = _evaluated(name, policy, goalie, rc, key, log)
    total_seconds = time.perf_counter() - started
    results = {
        "config": asdict(rc),
        "order": order,
        "summaries": summaries,
        "training": training,
        "record_seconds": record_seconds,
        "data": {"samples": len(data), "trials": data.num_trials},
        "train_seconds": train_seconds,
        "total_seconds": total_seconds,
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, torch {torch.__version__}, 1 thread",
    }
    # a rerun that found everything cached keeps the wall times of the run that filled the cache
    previous_path = Path(rc.work_dir) / "results.json"
    if previous_path.is_file():
        previous = json.loads(previous_path.read_text())
        if previous.get("config") == results["config"] and previous.get("total_seconds", 0) > total_seconds:
            results["total_seconds"] = previous["total_seconds"]
            results["train_seconds"] = previous["train_seconds"]
    results["tests"] = tests(summaries, rc)
    (Path(rc.work_dir) / "results.json").write_text(json.dumps(results, indent=2, default=str))
    log(f"ran every step ({total_seconds:.0f} s); results in {rc.work_dir}/results.json")
    return results


def tests(summaries: dict, rc: ReproduceConfig) -> dict:
    def pair(a, b):
        return compare([(a, summaries[a]), (b, summaries[b])])[0]

    found = {
        "lstm_vs_teacher": pair("teacher", "lstm_episodic"),
        "lstm_vs_mlp": pair("mlp", "lstm_episodic"),
        "lstm_vs_mlp_shuffled": pair("mlp_shuffled", "lstm_episodic"),
        "segmented_vs_episodic": pair("lstm_episodic", "lstm_segmented"),
        "segmented_vs_mlp": pair("mlp", "lstm_segmented"),
        "shuffled_vs_unshuffled": pair("mlp", "mlp_shuffled"),
    }
    for base in DAGGER_CHAINS:
        for i in range(1, rc.dagger_iterations + 1):
            found[f"{base}_dagger{i}_vs_base"] = pair(base, f"{base}_dagger{i}")
    if rc.thesis_encoding:
        found["thesis_vs_typed_mlp"] = pair("mlp_shuffled", "mlp_shuffled_thesis")
        found["thesis_vs_typed_lstm"] = pair("lstm_episodic", "lstm_episodic_thesis")
    return found


__all__ = ["DAGGER_CHAINS", "ReproduceConfig", "method_configs", "run", "tests"]
