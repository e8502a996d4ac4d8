"""``touchline reproduce``: regenerate docs/results/hfo_imitation.md and its figure, the thesis's
HFO imitation experiment on Touchline (agents.hfo.reproduce). Every step is cached under
``--work-dir``; a second run only rewrites the report unless the settings changed."""

from __future__ import annotations

import argparse
import sys
from dataclasses import fields

import teachers
from agents.hfo import reproduce
from agents.hfo.reproduce import ReproduceConfig


def add_arguments(parser: argparse.ArgumentParser) -> None:
    defaults = ReproduceConfig()
    for field in fields(ReproduceConfig):
        flag = "--" + field.name.replace("_", "-")
        value = getattr(defaults, field.name)
        if isinstance(value, bool):
            parser.add_argument(flag, action=argparse.BooleanOptionalAction, default=value, help=f"(default: {value})")
        else:
            parser.add_argument(flag, type=type(value), default=value, help=f"(default: {value})")


def run(args: argparse.Namespace) -> int:
    config = ReproduceConfig(**{field.name: getattr(args, field.name) for field in fields(ReproduceConfig)})
    reproduce.run(
        config,
        teacher=teachers.make("teacher"),
        goalie=teachers.make("goalie"),
        log=lambda text: print(text, file=sys.stderr, flush=True),
    )
    return 0
