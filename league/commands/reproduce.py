"""``touchline reproduce {hfo,navigation,baselines}``: regenerate a results page of docs/results/.

- ``hfo``: the thesis's HFO imitation experiment (``agents.hfo.reproduce``), every step cached under
  ``--work-dir`` (a second run only rewrites the page unless the settings changed), then
  docs/results/hfo_imitation.md and its figure (``agents.hfo.page``);
- ``navigation``: the thesis's navigation experiments (``agents.navigation.reproduce``), then
  docs/results/navigation.md and its plots (``agents.navigation.page``);
- ``baselines``: the hand-coded offense policies against the goalie (``league.baselines``),
  docs/results/hfo_baselines.md.

``--from-results FILE`` (hfo, navigation) rewrites a page from the ``results.json`` of an earlier
run, running nothing. The flags of hfo and navigation are the fields of their config dataclasses.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

from league.commands import seed_number, trial_count

EXPERIMENTS = {
    "hfo": "the thesis's HFO imitation experiment (docs/results/hfo_imitation.md)",
    "navigation": "the thesis's navigation experiments (docs/results/navigation.md)",
    "baselines": "the hand-coded offense policies against the goalie (docs/results/hfo_baselines.md)",
}


def add_config_arguments(parser: argparse.ArgumentParser, cls) -> None:
    """One flag per field of the dataclass ``cls`` (``--field-name``), its default the field's,
    its help the field's ``metadata["help"]``; tuples of ints take several values, booleans
    ``--name``/``--no-name``."""
    for f in dataclasses.fields(cls):
        flag, text = "--" + f.name.replace("_", "-"), f"{f.metadata.get('help', '')} (default: {f.default})"
        if isinstance(f.default, bool):
            parser.add_argument(flag, action=argparse.BooleanOptionalAction, default=f.default, help=text)
        elif isinstance(f.default, tuple):
            parser.add_argument(flag, type=int, nargs="+", default=f.default, help=text)
        else:
            parser.add_argument(flag, type=type(f.default), default=f.default, help=text)


def config_from_arguments(args: argparse.Namespace, cls):
    return cls(**{f.name: _value(getattr(args, f.name)) for f in dataclasses.fields(cls)})


def _value(value):
    return tuple(value) if isinstance(value, list) else value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from agents.hfo.reproduce import ReproduceConfig
    from agents.navigation.reproduce import Config as NavigationConfig

    experiments = parser.add_subparsers(dest="experiment", required=True)
    hfo = experiments.add_parser("hfo", help=EXPERIMENTS["hfo"], description=EXPERIMENTS["hfo"])
    add_config_arguments(hfo, ReproduceConfig)
    navigation = experiments.add_parser(
        "navigation", help=EXPERIMENTS["navigation"], description=EXPERIMENTS["navigation"]
    )
    add_config_arguments(navigation, NavigationConfig)
    for sub in (hfo, navigation):
        sub.add_argument(
            "--from-results",
            metavar="FILE",
            help="rewrite the page and its plots from the results.json of an earlier run (with that run's "
            "settings; only the output paths come from the flags), running nothing",
        )
    baselines = experiments.add_parser("baselines", help=EXPERIMENTS["baselines"], description=EXPERIMENTS["baselines"])
    baselines.add_argument("--trials", type=trial_count, default=1000, help="trials per policy (default: 1000)")
    baselines.add_argument("--seed", type=seed_number, default=1, help="HFO seed (default: 1)")
    baselines.add_argument("--out", default="docs/results/hfo_baselines.md", help="the page to write")


def _log(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def run(args: argparse.Namespace) -> int:
    if args.experiment == "hfo":
        from agents.hfo import page, reproduce

        config = config_from_arguments(args, reproduce.ReproduceConfig)
        if args.from_results:
            page.from_results(args.from_results, report=config.report, figure=config.figure, log=_log)
        else:
            page.write(reproduce.run(config, log=_log), config, log=_log)
    elif args.experiment == "navigation":
        from agents.navigation import page, reproduce

        config = config_from_arguments(args, reproduce.Config)
        source = args.from_results
        if not source:
            reproduce.run(config)
            source = reproduce.results_path(config)
        written = page.from_results(source, config.out)
        print(f"wrote {written} and its plots in {written.parent / 'navigation'}/")
    else:
        from league.baselines import write_baselines

        write_baselines(args.trials, args.seed, args.out, log=_log)
    return 0
