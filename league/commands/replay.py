"""``touchline replay REF [--save PATH]``: render stored trials, or a full match, in Rerun from their match
logs (the kind of log is read from its header)."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from league.commands import bounded
from sim.params import ConfigError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "ref",
        help="a tournament file or results store (narrow with --pairing/--trial), a "
        "match log of HFO trials: LOG.npz or LOG.npz#TRIAL, or a full match's log (touchline match --log)",
    )
    parser.add_argument("--pairing", help="offense line-up name, 'OFFENSE v DEFENSE' or the pairing id")
    parser.add_argument("--trial", type=bounded(0), help="trial number within the pairing")
    parser.add_argument("--limit", type=bounded(0), default=5, help="at most this many trials (0: all; default 5)")
    parser.add_argument(
        "--save", help="write .rrd instead of opening the viewer: a file for one trial, otherwise a folder"
    )
    parser.add_argument("--no-cones", action="store_true", help="leave out the view cones")
    parser.add_argument(
        "--check",
        action="store_true",
        help="re-simulate each trial and compare it with its log and the store (no viewer; with --save the "
        "recordings are written too); exits 1 when a trial differs or cannot be verified",
    )


def _file_name(title: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", title).strip("_") + ".rrd"


def _full_match(reference: str) -> bool:
    from sim import match_log

    file_part, mark, _ = reference.partition("#")
    if not (file_part.endswith(".npz") and Path(file_part).is_file()):
        return False
    if match_log.log_format(file_part) != match_log.FORMAT:
        return False
    if mark:
        raise ConfigError(f"{reference}: a full match's log holds one match; name the file alone, without '#'")
    return True


def _replay_match(args: argparse.Namespace) -> int:
    """A full match's log: one recording (``--save`` a file, or a folder for it), or ``--check``."""
    from league.match_replay import record_match
    from league.replay import open_viewer, temporary_folder
    from sim import match_log

    log = match_log.read(args.ref)
    title = Path(args.ref).stem
    failures = 0
    if args.check:
        problems = match_log.check(log)
        failures = bool(problems)
        print(f"{title}: " + ("re-simulates bit for bit" if not problems else "; ".join(problems)))
        if failures:
            print("touchline replay: the match failed the check", file=sys.stderr)
        if not args.save:
            return 1 if failures else 0
    if args.save and args.save.endswith(".rrd"):
        path = Path(args.save)
    else:
        path = (Path(args.save) if args.save else temporary_folder()) / _file_name(title)
    record_match(log, path, cones=not args.no_cones, title=title)
    print(path, file=sys.stderr)
    if not args.save:
        return open_viewer([path])
    return 1 if failures else 0


def run(args: argparse.Namespace) -> int:
    from league.replay import check, open_viewer, record_trial, select_trials, temporary_folder

    if _full_match(args.ref):
        return _replay_match(args)
    selected = select_trials(args.ref, pairing=args.pairing, trial=args.trial, limit=args.limit or None)
    failures = 0
    if args.check:
        for title, stored, row in selected:
            problems = check(stored, row)
            failures += bool(problems)
            print(f"{title}: " + ("re-simulates bit for bit" if not problems else "; ".join(problems)))
        if failures:
            print(f"touchline replay: {failures} of {len(selected)} trials failed the check", file=sys.stderr)
        if not args.save:
            return 1 if failures else 0
    if args.save and len(selected) == 1 and args.save.endswith(".rrd"):
        paths = [record_trial(selected[0][1], args.save, cones=not args.no_cones, title=selected[0][0])]
    else:
        folder = Path(args.save) if args.save else temporary_folder()
        paths = [
            record_trial(stored, folder / _file_name(title), cones=not args.no_cones, title=title)
            for title, stored, _ in selected
        ]
    for path in paths:
        print(path, file=sys.stderr)
    if not args.save:
        return open_viewer(paths)
    return 1 if failures else 0
