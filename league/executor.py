"""Executors: where batches of trials run. A local process pool by default; Ray as an optional extra.

A *unit* is a picklable dict naming one pairing, its seats and a list of trial indices; ``run_unit``
plays it in whatever process it lands in and returns plain rows for the store. Executors only move
units and results around: ``Executor.run(units)`` yields each result as it completes.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
import traceback
from collections.abc import Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from sim import matchlog
from sim.hfo import HFOConfig
from sim.params import ConfigError, ServerParams


class AgentFailure(Exception):
    """A participant could not play: ``status`` is TIMEOUT, ERROR or INVALID."""

    def __init__(self, participant: str, status: str, detail: str):
        super().__init__(f"{participant}: {status}: {detail}")
        self.participant, self.status, self.detail = participant, status, detail


# -- building policies ------------------------------------------------------------------------------
def build_policy(participant: dict):
    """A local policy for one seat from a participant description (``Participant`` as a dict)."""
    kind, source, name = participant["kind"], participant["source"], participant["name"]
    try:
        if kind == "builtin":
            import teachers

            return teachers.make(source)
        if kind == "checkpoint":
            import torch

            from agents.hfo.policy import load_policy

            torch.set_num_threads(1)  # one worker process per core: more threads only contend
            return load_policy(source, name=name)
        if kind == "learned":
            from league.learned import learned_policy

            return learned_policy(source, checkpoint=participant.get("checkpoint"))
    except AgentFailure:
        raise
    except Exception as error:  # a broken checkpoint or class is this participant's failure, not ours
        raise AgentFailure(name, "ERROR", f"cannot load {kind} {source!r}: {type(error).__name__}: {error}") from error
    raise AgentFailure(name, "ERROR", f"{kind} participants cannot sit in a local seat")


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
        if any(seat["kind"] == "remote" for seat in unit["seats"]):
            from league.remote import play_remote_trials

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
            for seat, count in enumerate(log.invalid_actions):
                if count:
                    result["statuses"].append(
                        {
                            "participant": unit["seats"][seat]["name"],
                            "seat": seat,
                            "trial": log.record.trial,
                            "status": "INVALID",
                            "detail": f"{count} unreadable or failing action(s)",
                        }
                    )
            for seat, count in enumerate(log.late):
                if count:
                    result["statuses"].append(
                        {
                            "participant": unit["seats"][seat]["name"],
                            "seat": seat,
                            "trial": log.record.trial,
                            "status": "TIMEOUT",
                            "detail": f"{count} cycle(s) past the deadline (NOOP played)",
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


# -- executors --------------------------------------------------------------------------------------
def _watch_parent(parent: int) -> None:
    """Worker initializer: leave when the tournament process is gone (even after a SIGKILL)."""

    def watch():
        while True:
            if os.getppid() != parent:
                os._exit(1)
            time.sleep(0.5)

    threading.Thread(target=watch, daemon=True, name="parent-watch").start()


def _is_remote(unit: dict) -> bool:
    return any(seat["kind"] == "remote" for seat in unit["seats"])


class ProcessExecutor:
    """A local pool of worker processes (spawned, so no thread or lock state is inherited). Units
    with a remote agent are served one at a time in this process, beside the pool, since they
    share the tournament's zenoh endpoint."""

    def __init__(self, workers: int):
        self.workers = workers or os.cpu_count() or 1

    def run(self, units: Iterable[dict]) -> Iterator[dict]:
        units = list(units)
        remote = [unit for unit in units if _is_remote(unit)]
        units = [unit for unit in units if not _is_remote(unit)]
        for unit in remote:
            yield run_unit(unit)
        if not units:
            return
        context = multiprocessing.get_context("spawn")
        pool = ProcessPoolExecutor(
            max_workers=min(self.workers, len(units)),
            mp_context=context,
            initializer=_watch_parent,
            initargs=(os.getpid(),),
        )
        try:
            pending = {pool.submit(run_unit, unit) for unit in units}
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    yield future.result()
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


class RayExecutor:
    """Fans units out over a Ray cluster (``pip install touchline[ray]``). ``address=""`` starts a
    local instance with ``workers`` CPUs; ``"auto"`` or ``ray://...`` joins an existing cluster."""

    def __init__(self, workers: int, address: str = ""):
        try:
            import ray
        except ImportError as error:
            raise ConfigError("the ray backend needs Ray: pip install 'touchline[ray]'") from error
        self.ray = ray
        self.workers = workers or os.cpu_count() or 1
        self.address = address

    def run(self, units: Iterable[dict]) -> Iterator[dict]:
        ray = self.ray
        units = list(units)
        if not units:
            return
        started_here = not ray.is_initialized()
        if started_here:
            if self.address:
                ray.init(address=self.address, log_to_driver=False)
            else:
                ray.init(num_cpus=self.workers, include_dashboard=False, log_to_driver=False)
        try:
            remote = ray.remote(num_cpus=1)(run_unit)
            pending = [remote.remote(unit) for unit in units]
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                for reference in done:
                    yield ray.get(reference)
        finally:
            if started_here:
                ray.shutdown()


def make_executor(backend: str, workers: int, ray_address: str = ""):
    if backend == "ray":
        return RayExecutor(workers, ray_address)
    return ProcessExecutor(workers)


__all__ = ["AgentFailure", "ProcessExecutor", "RayExecutor", "build_policy", "make_executor", "run_unit"]
