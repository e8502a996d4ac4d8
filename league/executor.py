"""Executors: where units run. A local process pool by default; Ray as an optional extra.

Executors only transport: ``Executor.run(units)`` sends each unit (``league.units``: a picklable
batch of one pairing's trials) to ``league.units.run_unit`` in some process and yields each result
as it completes. What a unit is and how it is played is ``league.units``'s business.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from collections.abc import Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from league.units import has_remote, run_unit
from sim.params import ConfigError


# -- executors --------------------------------------------------------------------------------------
def _watch_parent(parent: int) -> None:
    """Worker initializer: leave when the tournament process is gone (even after a SIGKILL)."""

    def watch():
        while True:
            if os.getppid() != parent:
                os._exit(1)
            time.sleep(0.5)

    threading.Thread(target=watch, daemon=True, name="parent-watch").start()


class ProcessExecutor:
    """A local pool of worker processes (spawned, so no thread or lock state is inherited). Units
    with a remote agent are served one at a time in this process, beside the pool, since they
    share the tournament's zenoh endpoint."""

    def __init__(self, workers: int):
        self.workers = workers or os.cpu_count() or 1

    def run(self, units: Iterable[dict]) -> Iterator[dict]:
        units = list(units)
        remote = [unit for unit in units if has_remote(unit)]
        units = [unit for unit in units if not has_remote(unit)]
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


__all__ = ["ProcessExecutor", "RayExecutor", "make_executor"]
