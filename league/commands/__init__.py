"""One module per ``touchline`` subcommand (see league.cli.COMMANDS), and the argument types they
share: a bad number is an argparse error naming the option (exit 2), never a traceback later."""

from __future__ import annotations

import argparse

MAX_SEED = 2**63 - 1  #: seeds are non-negative 64-bit integers (numpy's SeedSequence takes no negative one)
MAX_TRIALS = 10**9  #: about 30 years of trials at 1000 a second: a larger count is a typing error


def bounded(low: int, high: int | None = None, what: str = "a whole number"):
    """An argparse ``type``: an integer in ``low..high`` (``high`` None: no upper bound)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} is needed, got {text!r}") from None
        if value < low or (high is not None and value > high):
            span = f">= {low}" if high is None else f"{low}..{high}"
            raise argparse.ArgumentTypeError(f"must be {span}, got {value}")
        return value

    return parse


seed_number = bounded(0, MAX_SEED, "a non-negative whole number")
trial_count = bounded(1, MAX_TRIALS)
