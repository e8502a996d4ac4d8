"""``touchline train --config FILE``: train an MLP or LSTM on demonstrations (the ``[train]``
table, see agents.hfo.train.TrainConfig), then run DAgger if the file has a ``[dagger]`` table."""

from __future__ import annotations

import argparse
from pathlib import Path

import teachers
from agents.hfo import dagger
from agents.hfo.data import load
from agents.hfo.train import load_config, train
from sim.hfo import HFOConfig
from sim.params import ConfigError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", required=True, help="training TOML file ([train], optional [dagger], [hfo])")
    parser.add_argument("--data", help="demonstrations directory (overrides train.data)")
    parser.add_argument("--out", help="checkpoint file (overrides train.out)")
    parser.add_argument("--seed", type=int, help="training seed (overrides train.seed)")
    parser.add_argument("--resume", action="store_true", help="continue from the checkpoint's training state")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    cfg, dagger_table = load_config(args.config)
    changes = {
        key: value for key, value in (("data", args.data), ("out", args.out), ("seed", args.seed)) if value is not None
    }
    cfg = cfg.replace(**changes)
    if not cfg.data or not cfg.out:
        raise ConfigError(f"{args.config}: train.data and train.out are needed (or --data and --out)")
    data = load(cfg.data)
    result = train(cfg, data, resume=args.resume, progress=not args.no_progress)
    print(
        f"{cfg.name}: {result.epochs} epochs ({result.stopped}), best validation loss {result.best_validation:.5f} "
        f"at epoch {result.best_epoch}, {result.seconds:.1f} s, {len(data)} samples -> {cfg.out}"
    )
    if dagger_table:
        options = dagger.DaggerConfig.from_mapping(dagger_table)
        hfo = HFOConfig.from_toml(args.config).replace(offense=1, defense=1)
        iterations = dagger.run(
            cfg,
            result,
            data,
            teachers.make(options.teacher),
            [teachers.make("goalie")],
            hfo,
            iterations=options.iterations,
            samples=options.samples,
            seed=options.seed,
            schedule=dagger.beta_schedule(options.beta),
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
