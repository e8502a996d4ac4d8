"""``touchline train --config FILE``: train an MLP or LSTM on demonstrations (the ``[train]``
table, see agents.hfo.train.TrainConfig), then run DAgger if the file has a ``[dagger]`` table
(agents.hfo.dagger.DaggerConfig; its trials are ``[hfo]``'s, 1v1). The whole file is checked
before training starts."""

from __future__ import annotations

import argparse
from pathlib import Path

from agents.hfo import dagger
from agents.hfo.data import load
from agents.hfo.train import load_config, train
from agents.policies import resolve_policy
from league.commands import seed_number
from sim.config import ConfigError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", required=True, help="training TOML file ([train], optional [dagger], [hfo])")
    parser.add_argument("--data", help="demonstrations directory (overrides train.data)")
    parser.add_argument("--out", help="checkpoint file (overrides train.out)")
    parser.add_argument("--seed", type=seed_number, help="training seed (overrides train.seed)")
    parser.add_argument("--resume", action="store_true", help="continue from the checkpoint's training state")
    parser.add_argument("--force", action="store_true", help="replace an existing checkpoint (without --resume)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    file = load_config(args.config)
    options = schedule = teacher = None
    if file.dagger is not None:
        where = f"{args.config} [dagger]"
        options = dagger.DaggerConfig.from_mapping(file.dagger, where)
        try:
            schedule = dagger.beta_schedule(options.beta)
            teacher = resolve_policy(options.teacher)
        except ValueError as error:  # a ConfigError too
            raise ConfigError(f"{where}: {error}") from error
    cfg = file.train
    changes = {
        key: value for key, value in (("data", args.data), ("out", args.out), ("seed", args.seed)) if value is not None
    }
    cfg = cfg.replace(**changes)
    if not cfg.data or not cfg.out:
        raise ConfigError(f"{args.config}: train.data and train.out are needed (or --data and --out)")
    if Path(cfg.out).exists() and not (args.resume or args.force):
        raise ConfigError(
            f"{cfg.out} exists: pass --resume to continue its training or --force to replace it (training writes "
            "the checkpoint after every epoch)"
        )
    data = load(cfg.data)
    result = train(cfg, data, resume=args.resume, progress=not args.no_progress)
    print(
        f"{cfg.name}: {result.epochs} epochs ({result.stopped}), best validation loss {result.best_validation:.5f} "
        f"at epoch {result.best_epoch}, {result.seconds:.1f} s, {len(data)} samples -> {cfg.out}"
    )
    if options is not None:
        iterations = dagger.run(
            cfg,
            result,
            data,
            teacher,
            [resolve_policy("goalie")],
            file.hfo,
            iterations=options.iterations,
            samples=options.samples,
            seed=options.seed,
            schedule=schedule,
            warm_start=options.warm_start,
            out_dir=Path(cfg.out).parent,
            progress=not args.no_progress,
        )
        for step in iterations:
            print(
                f"  DAgger {step.iteration}: beta {step.beta:.3f}, +{step.added} samples = {step.total}, "
                f"{step.result.epochs} epochs, {step.result.seconds:.1f} s -> {step.checkpoint}"
            )
    return 0
