"""Where the real HFO is: ``--hfo-dir`` or ``TOUCHLINE_HFO_DIR``, checked before anything starts."""

from __future__ import annotations

import os
from pathlib import Path

from sim.params import ConfigError

HFO_URL = "https://github.com/LARG/HFO"
HFO_DIR_VARIABLE = "TOUCHLINE_HFO_DIR"
#: what a built HFO directory holds (HFO's own ``bin/`` and ``hfo/`` after ``make install``)
REQUIRED = ("bin/HFO", "bin/rcssserver", "bin/teams/base/sample_player", "hfo/hfo.py", "hfo/libhfo_c.so")


class HFONotFound(ConfigError):
    """The real HFO was asked for but is not there; the message says where to get it."""


def find_hfo(path: str | os.PathLike | None = None) -> Path:
    """The HFO directory: ``path`` if given, else ``$TOUCHLINE_HFO_DIR``. Raises ``HFONotFound``
    naming what is missing and where to get HFO."""
    given = path if path is not None else os.environ.get(HFO_DIR_VARIABLE)
    if not given:
        raise HFONotFound(
            f"the real HFO is needed here: pass --hfo-dir DIR or set {HFO_DIR_VARIABLE} to a built HFO "
            f"(a directory with bin/HFO and hfo/hfo.py; build it from {HFO_URL})"
        )
    root = Path(given).expanduser().resolve()
    if not root.is_dir():
        raise HFONotFound(f"HFO directory {root} does not exist (build HFO from {HFO_URL})")
    missing = [name for name in REQUIRED if not (root / name).exists()]
    if missing:
        raise HFONotFound(
            f"{root} is not a built HFO: missing {', '.join(missing)} (build HFO from {HFO_URL}; "
            "its bin/ and hfo/ folders are what is needed)"
        )
    return root


def hfo_available(path: str | os.PathLike | None = None) -> bool:
    """True when ``find_hfo(path)`` would succeed."""
    try:
        find_hfo(path)
    except HFONotFound:
        return False
    return True
