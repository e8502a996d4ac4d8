"""Units: a batch of one pairing's trials, as the runner plans it and a worker plays it.

A *unit* is a picklable dict naming one pairing, its seats (participant descriptions) and a list of
trial indices; ``make_units`` plans the units of a tournament's missing trials from its store, and
``run_unit`` plays one in whatever process it lands in and returns plain rows for the store. Local
seats only: ``sim.matchlog.play_trials`` (the in-process trial loop with a match-log recorder);
with a remote agent: ``league.remote`` (the same loop behind the match server). Executors
(``league.executor``) only move units and results around.
"""

from __future__ import annotations

import dataclasses
import json
import time
import traceback
from pathlib import Path
from typing import TYPE_CHECKING

from league.participants import AgentFailure, build_policy, is_remote
from sim import matchlog
from sim.hfo import HFOConfig
from sim.params import ServerParams

if TYPE_CHECKING:  # a worker process plays units; it needs neither
    from league.store import Store
    from league.tournament import Tournament


def make_units(
    tournament: Tournament, store: Store, tournament_id: int, log_dir: str, learned: dict[str, Path]
) -> tuple[list[dict], int]:
    """The units that play every pending pairing's missing trials (in batches of
    ``[execution] batch``; a pairing with a remote agent as one unit), and the trials already done."""
    participants = {p.name: dataclasses.asdict(p) for p in tournament.participants}
    for participant in participants.values():
        if participant["kind"] == "learned":  # workers load the file resolved here, they never train
            participant["checkpoint"] = str(learned[participant["source"]])
    hfo, server = dataclasses.asdict(tournament.hfo), dataclasses.asdict(tournament.server)
    units, done_total = [], 0
    for row in store.pairings(tournament_id):
        done = store.done_trials(row["id"])
        done_total += len(done)
        if row["status"] != "PENDING":
            continue
        missing = [k for k in range(tournament.trials) if k not in done]
        members = [*json.loads(row["offense_members"]), *json.loads(row["defense_members"])]
        seats = [participants[name] for name in members]
        remote = any(is_remote(seat) for seat in seats)
        # a remote agent is one process: its pairing runs as one unit, not as parallel batches
        size = len(missing) if remote else tournament.execution.batch
        for start in range(0, len(missing), max(size, 1)):
            chunk = missing[start : start + size]
            unit = {
                "tournament": tournament.name,
                "pairing_id": row["id"],
                "pairing": f"{row['offense']} v {row['defense']}",
                "trials": chunk,
                "hfo": hfo,
                "server": server,
                "seats": seats,
                "log_path": None,
                "log_ref": None,
                "remote": tournament.remote,
            }
            if tournament.match_logs:
                relative = f"{log_dir}/p{row['id']:04d}/{chunk[0]:06d}-{chunk[-1]:06d}.npz"
                unit["log_path"] = str(store.path.parent / relative)
                unit["log_ref"] = relative
            units.append(unit)
    return units, done_total


def has_remote(unit: dict) -> bool:
    """Whether a remote agent sits in the unit's pairing (it is served, not played in a worker)."""
    return any(is_remote(seat) for seat in unit["seats"])


_cache: dict = {"key": None, "policies": None}


def _policies(unit: dict) -> list:
    key = (unit["tournament"], unit["pairing_id"])
    if _cache["key"] != key:
        _cache["key"], _cache["policies"] = None, None
        _cache["policies"] = [build_policy(seat) for seat in unit["seats"]]
        _cache["key"] = key
    return _cache["policies"]


def run_unit(unit: dict) -> dict:
    """Play one unit's trials; never raises (failures come back as ``failure``)."""
    started = time.perf_counter()
    result = {"pairing_id": unit["pairing_id"], "trials": unit["trials"], "rows": [], "statuses": [], "failure": None}
    try:
        config = HFOConfig(**unit["hfo"])
        params = ServerParams(**unit["server"])
        if has_remote(unit):
            from league.remote import play_remote_trials  # zenoh is loaded only where an agent joins

            logs, left = play_remote_trials(config, params, unit)
            for event in left:
                seat = event.get("seat")
                result["statuses"].append(
                    {
                        "participant": unit["seats"][seat]["name"] if seat is not None else "?",
                        "seat": seat,
                        "trial": event.get("trial"),
                        "status": "ERROR",
                        "detail": f"left the match at cycle {event.get('cycle')}; {event.get('plays')} played for it",
                    }
                )
        else:
            logs = matchlog.play_trials(
                config, _policies(unit), unit["trials"], params=params, keep_arrays=unit["log_path"] is not None
            )
        reference = None
        if unit["log_path"] is not None:
            matchlog.write(
                unit["log_path"],
                config,
                params,
                [seat["name"] for seat in unit["seats"]],
                logs,
                extra={"tournament": unit["tournament"], "pairing": unit["pairing"]},
            )
            reference = unit["log_ref"]
        for log in logs:
            row = log.record.summary()
            row["match_log"] = f"{reference}#{log.record.trial}" if reference else None
            result["rows"].append(row)
            for status, counts, detail in (
                ("INVALID", log.invalid_actions, "{} unreadable or failing action(s)"),
                ("TIMEOUT", log.late, "{} cycle(s) past the deadline (NOOP played)"),
            ):
                for seat, count in enumerate(counts):
                    if count:
                        result["statuses"].append(
                            {
                                "participant": unit["seats"][seat]["name"],
                                "seat": seat,
                                "trial": log.record.trial,
                                "status": status,
                                "detail": detail.format(count),
                            }
                        )
    except AgentFailure as failure:
        result["failure"] = {"participant": failure.participant, "status": failure.status, "detail": failure.detail}
    except Exception as error:  # a bug in a worker must not stop the tournament either
        result["failure"] = {
            "participant": None,
            "status": "ERROR",
            "detail": f"{type(error).__name__}: {error}\n{traceback.format_exc(limit=5)}",
        }
    result["seconds"] = time.perf_counter() - started
    return result


__all__ = ["has_remote", "make_units", "run_unit"]
