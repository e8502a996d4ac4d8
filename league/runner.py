"""Running a tournament: schedule the missing trials, execute them, commit each batch.

Crash safety: the store is the only state. A batch is committed in one transaction with its trials'
(pairing, trial) keys, so after a kill (even SIGKILL) ``resume`` finds exactly the trials that are
missing and plays them with the same seeds; a half-written batch is simply played again.
"""

from __future__ import annotations

import os
import sys
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from league.executor import make_executor
from league.store import Store, file_hash
from league.tournament import Tournament
from league.units import make_units
from sim.params import ConfigError

SHORT = {"GOAL": "goal", "CAPTURED_BY_DEFENSE": "captured", "OUT_OF_BOUNDS": "out", "OUT_OF_TIME": "time"}


@dataclass
class RunSummary:
    tournament_id: int
    store: Path
    played: int  #: trials played by this run
    total: int  #: trials stored now
    seconds: float
    failed_pairings: list[str]


def run_tournament(
    tournament: Tournament,
    *,
    resume: bool = False,
    progress: bool = True,
    workers: int | None = None,
    backend: str | None = None,
) -> RunSummary:
    """Run (or, with ``resume``, finish) a tournament into its store."""
    started = time.perf_counter()
    store = Store(tournament.store, create=True)
    try:
        existing = store.tournament(tournament.name)
        if existing is not None and not resume:
            raise ConfigError(
                f"{tournament.store} already holds tournament {tournament.name!r}: pass --resume to "
                "finish it, or remove the store to start again"
            )
        if existing is not None and existing["spec_hash"] != tournament.fingerprint_hash():
            raise ConfigError(
                f"{tournament.source or tournament.name}: the tournament changed since its run began "
                f"(participants, HFO settings, seed or trials differ from {tournament.store}); "
                "resume needs the same file"
            )
        log_dir = os.path.relpath(tournament.log_dir, tournament.store.parent)
        learned = _learned_checkpoints(tournament, progress)
        hashes = {p.name: file_hash(p.source) for p in tournament.participants if p.kind == "checkpoint"}
        hashes.update({p.name: file_hash(learned[p.source]) for p in tournament.participants if p.kind == "learned"})
        if existing is None:
            tournament_id = store.create_tournament(tournament, hashes, log_dir)
        else:
            tournament_id = existing["id"]
            _check_same_agents(tournament, store, tournament_id, hashes)
        units, done_before = make_units(tournament, store, tournament_id, log_dir, learned)
        pairing_names = {row["id"]: f"{row['offense']} v {row['defense']}" for row in store.pairings(tournament_id)}
        remaining = Counter(unit["pairing_id"] for unit in units)
        total = tournament.trials * len(pairing_names)
        counts = Counter(row["outcome"] for row in store.trials(tournament_id))
        failed: dict[int, str] = {}
        played = 0
        executor = make_executor(
            backend or tournament.execution.backend,
            tournament.execution.workers if workers is None else workers,
            tournament.execution.ray_address,
        )
        with tqdm(
            total=total,
            initial=done_before,
            unit="trial",
            disable=not progress or None,
            file=sys.stderr,
            desc=tournament.name,
            smoothing=0.1,
        ) as bar:
            bar.set_postfix_str(_counts_text(counts))
            for result in executor.run(units):
                pairing_id = result["pairing_id"]
                remaining[pairing_id] -= 1
                with store.transaction():
                    if pairing_id in failed:
                        pass  # the pairing already failed: later batches are not counted
                    elif result["failure"] is not None:
                        failure = result["failure"]
                        participant = failure["participant"] or "?"
                        store.add_status(pairing_id, participant, failure["status"], failure["detail"])
                        store.set_pairing_status(pairing_id, failure["status"], f"{participant}: {failure['detail']}")
                        failed[pairing_id] = failure["status"]
                        bar.write(
                            f"{pairing_names[pairing_id]}: {participant} {failure['status']}: "
                            f"{failure['detail'].splitlines()[0]} (pairing skipped)"
                        )
                    else:
                        added = store.add_trials(pairing_id, result["rows"])
                        for status in result["statuses"]:
                            store.add_status(
                                pairing_id,
                                status["participant"],
                                status["status"],
                                status["detail"],
                                seat=status["seat"],
                                trial=status["trial"],
                            )
                        if remaining[pairing_id] == 0:
                            store.set_pairing_status(pairing_id, "DONE")
                        played += added
                        counts.update(row["outcome"] for row in result["rows"])
                        bar.update(added)
                bar.set_postfix_str(_counts_text(counts))
        # pairings with nothing left to play (already complete when resuming) are done too
        with store.transaction():
            for row in store.pairings(tournament_id):
                if row["status"] == "PENDING" and len(store.done_trials(row["id"])) == tournament.trials:
                    store.set_pairing_status(row["id"], "DONE")
        store.finish_tournament(tournament_id)
        stored = len(store.trials(tournament_id))
    finally:
        store.close()
    return RunSummary(
        tournament_id=tournament_id,
        store=tournament.store,
        played=played,
        total=stored,
        seconds=time.perf_counter() - started,
        failed_pairings=[pairing_names[p] for p in failed],
    )


def _learned_checkpoints(tournament: Tournament, progress: bool) -> dict[str, Path]:
    """Train (first use) or read back the learned agents, once, in this process."""
    names = [p.source for p in tournament.participants if p.kind == "learned"]
    if not names:
        return {}
    from league.learned import resolve

    started = time.perf_counter()
    log = (lambda message: print(message, file=sys.stderr)) if progress else (lambda message: None)
    paths = resolve(names, tournament.learned_settings(), log=log)
    log(
        f"learned agents ready in {time.perf_counter() - started:.1f} s: "
        + ", ".join(f"{name}={path}" for name, path in paths.items())
    )
    return paths


def _check_same_agents(tournament: Tournament, store: Store, tournament_id: int, hashes: dict[str, str]) -> None:
    """Resuming with a checkpoint that changed since the run began would mix two agents' trials."""
    stored = {row["name"]: row["checkpoint_hash"] for row in store.participants(tournament_id)}
    changed = sorted(name for name, digest in hashes.items() if stored.get(name) not in (None, digest))
    if changed:
        raise ConfigError(
            f"{tournament.store}: the checkpoint of {', '.join(changed)} changed since the run began "
            "(retrained or replaced); resume needs the same agents, or remove the store to start again"
        )


def _counts_text(counts: Counter) -> str:
    return " ".join(f"{short}={counts.get(name, 0)}" for name, short in SHORT.items())


__all__ = ["RunSummary", "run_tournament"]
