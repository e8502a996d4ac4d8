"""The ``touchline`` command. Each subcommand lives in its own module under ``league.commands``
with ``add_arguments(parser)`` and ``run(args) -> int``; modules are imported only when used, so
``touchline --help`` stays fast and a missing optional extra breaks only its own command.

Errors a user can fix (``ConfigError``) print one line and exit 2; output closed early (``touchline
hfo --json | head``) ends the command quietly with 141 (128 + SIGPIPE), as Unix filters do."""

from __future__ import annotations

import argparse
import faulthandler
import importlib
import io
import os
import signal
import sys
from importlib import metadata

from sim.params import ConfigError

#: name -> (module, one-line help)
COMMANDS = {
    "hfo": ("league.commands.hfo", "run HFO trials in-process and print the outcome table"),
    "match": ("league.commands.match", "play one full match between two hand-coded teams, optionally logged"),
    "serve": ("league.commands.serve", "run an HFO, arena or full-match session that network agents join over zenoh"),
    "play": ("league.commands.play", "connect a policy to a running server as a network agent"),
    "play-team": ("league.commands.play_team", "play one team of a served full match: all its seats from one process"),
    "record": ("league.commands.record", "record demonstrations of a policy"),
    "train": ("league.commands.train", "train a learned policy from a TOML config"),
    "evaluate": ("league.commands.evaluate", "evaluate and compare policies over seeded trials"),
    "reproduce": ("league.commands.reproduce", "regenerate a results page: hfo, navigation or baselines"),
    "tournament": ("league.commands.tournament", "run (or resume) an HFO tournament from a TOML file"),
    "league": ("league.commands.league", "play (or resume) a season of full matches into a league table"),
    "report": ("league.commands.report", "print and write the report of a tournament"),
    "replay": ("league.commands.replay", "open a stored trial or a full match in Rerun or save it as .rrd"),
}


def version() -> str:
    try:
        return metadata.version("touchline")
    except metadata.PackageNotFoundError:
        return "unknown (not installed)"


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(prog="touchline", description="Touchline: HFO soccer for imitation learning")
    parser.add_argument("--version", action="version", version=f"touchline {version()}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    wanted = argv[0] if argv and not argv[0].startswith("-") else None
    for name, (module_name, help_text) in COMMANDS.items():
        sub = subparsers.add_parser(name, help=help_text, description=help_text)
        if name == wanted:
            try:
                module = importlib.import_module(module_name)
            except ModuleNotFoundError as error:
                print(f"touchline {name}: not available ({error})", file=sys.stderr)
                return 2
            module.add_arguments(sub)
            sub.set_defaults(handler=module.run)
    args = parser.parse_args(argv)
    if hasattr(signal, "SIGUSR1"):  # `kill -USR1 PID` prints every thread's stack: a hung server or agent tells where
        try:
            faulthandler.register(signal.SIGUSR1, all_threads=True)
        except (AttributeError, ValueError, io.UnsupportedOperation):  # stderr without a file (called in-process)
            pass
    if not getattr(args, "handler", None):
        parser.print_help()
        return 0 if args.command is None else 2
    try:
        status = int(args.handler(args) or 0)
        sys.stdout.flush()  # a closed pipe shows here, not at the interpreter's exit
        return status
    except BrokenPipeError:
        # nobody reads any more: send what is left to /dev/null so that the exit's flush is quiet
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except ConfigError as error:
        print(f"touchline {args.command}: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"touchline {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
