"""The real HFO as a reference: run it, drive Touchline policies in it, read what its server did.

- ``locate``: find a built HFO (``--hfo-dir`` or ``TOUCHLINE_HFO_DIR``); without one, a clear error
  says where to get it (https://github.com/LARG/HFO).
- ``launcher``: start HFO's launcher from a scratch directory on a free port block; stop it by its
  process group.
- ``seat`` and ``driver``: Touchline policies in HFO agent seats, one process per seat
  (``run_trials_in_hfo``).
- ``rcg`` and ``rcl``: parsers of rcssserver's game log and command log.
- ``golden``: the golden traces under ``tests/golden`` (``record_golden`` records them, ``compare``
  replays them in Touchline's engine).

Nothing here is needed to install, run or test Touchline; only these modules start HFO.
"""

from sim.reference.locate import HFO_DIR_VARIABLE, HFO_URL, HFONotFound, find_hfo, hfo_available

__all__ = ["HFO_DIR_VARIABLE", "HFO_URL", "HFONotFound", "find_hfo", "hfo_available"]
