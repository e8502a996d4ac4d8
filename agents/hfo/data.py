"""Demonstrations: per-trial sequences of observation, action and outcome, on disk and in memory.

On-disk format (``touchline-demonstrations``, version 1): a directory holding

- ``meta.json``: format name and version, sample and trial counts, the HFO config, the recording
  seed, the recorded seat, the feature layout (set, size, teammates, opponents) and library
  versions, plus any extra provenance (DAgger iteration, beta);
- ``arrays.npz``: plain NumPy arrays, read with ``allow_pickle=False``:
  ``observations`` (N, F) float32, ``actions`` (N, 3) float64 ``(type, power, direction)``,
  ``offsets`` (T + 1,) int64 (trial k is rows ``offsets[k]:offsets[k + 1]``), ``outcomes`` (T,)
  int8 (``sim.hfo.Outcome``; 0 = the trial was cut short by the sample budget) and ``seeds`` (T,)
  uint64 (each trial's seed).

Rows are stored flat with trial offsets (as ragged arrays are in CSR matrices): whole trials,
fixed-length segments and shuffled samples are all cheap views of the same two arrays, and any tool
with a zip and ``.npy`` reader (NumPy, Julia, Rust's ``npyz``) reads it without running code.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sim.params import ConfigError

FORMAT = "touchline-demonstrations"
VERSION = 1
ARRAYS = ("observations", "actions", "offsets", "outcomes", "seeds")


class DatasetError(ConfigError):
    """A demonstrations directory that cannot be used; the message names what is wrong."""


@dataclass
class Demonstrations:
    """Trials of (observation, action) pairs stored flat with offsets; see the module docstring."""

    observations: np.ndarray
    actions: np.ndarray
    offsets: np.ndarray
    outcomes: np.ndarray
    seeds: np.ndarray
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        self.observations = np.asarray(self.observations, dtype=np.float32)
        self.actions = np.asarray(self.actions, dtype=np.float64)
        self.offsets = np.asarray(self.offsets, dtype=np.int64)
        self.outcomes = np.asarray(self.outcomes, dtype=np.int8)
        self.seeds = np.asarray(self.seeds, dtype=np.uint64)
        self.validate()

    # -- checks ------------------------------------------------------------------------------------
    def validate(self, where: str = "demonstrations") -> None:
        problems = []
        n = len(self.observations)
        if self.observations.ndim != 2:
            problems.append(f"observations must be 2-D (samples, features), got shape {self.observations.shape}")
        if self.actions.shape != (n, 3):
            problems.append(f"actions must have shape ({n}, 3), got {self.actions.shape}")
        if self.offsets.ndim != 1 or len(self.offsets) < 1 or self.offsets[0] != 0 or self.offsets[-1] != n:
            problems.append(f"offsets must run from 0 to the sample count {n}")
        elif np.any(np.diff(self.offsets) <= 0):
            problems.append("offsets must be strictly increasing (no empty trials)")
        trials = max(len(self.offsets) - 1, 0)
        if len(self.outcomes) != trials or len(self.seeds) != trials:
            problems.append(
                f"outcomes and seeds need one entry per trial ({trials}), got "
                f"{len(self.outcomes)} and {len(self.seeds)}"
            )
        if not problems and n and not np.all(np.isfinite(self.observations)):
            problems.append("observations contain NaN or infinite values")
        if not problems and n and not np.all(np.isfinite(self.actions)):
            problems.append("actions contain NaN or infinite values")
        size = self.meta.get("features", {}).get("size")
        if not problems and size is not None and self.observations.shape[1] != size:
            problems.append(f"meta.json says {size} features but observations have {self.observations.shape[1]}")
        if problems:
            raise DatasetError(f"{where}: " + "; ".join(problems))

    # -- sizes ---------------------------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.observations)

    @property
    def num_trials(self) -> int:
        return len(self.offsets) - 1

    @property
    def feature_size(self) -> int:
        return self.observations.shape[1]

    @property
    def lengths(self) -> np.ndarray:
        return np.diff(self.offsets)

    # -- views -----------------------------------------------------------------------------------------
    def trial(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        start, end = self.offsets[k], self.offsets[k + 1]
        return self.observations[start:end], self.actions[start:end]

    def trials(self):
        """Whole trials, in recording order: ``(observations, actions)`` per trial."""
        for k in range(self.num_trials):
            yield self.trial(k)

    def segments(self, length: int):
        """All trials concatenated and re-cut into ``length``-step segments (the last may be
        shorter), in order: the thesis's "segmented" sequences, which cross trial boundaries."""
        if length < 1:
            raise ValueError(f"segment length must be >= 1, got {length}")
        for start in range(0, len(self), length):
            yield self.observations[start : start + length], self.actions[start : start + length]

    def samples(self, rng: np.random.Generator | None = None):
        """Every ``(observation, action)`` row; shuffled when ``rng`` is given."""
        order = np.arange(len(self)) if rng is None else rng.permutation(len(self))
        return self.observations[order], self.actions[order]

    def select(self, trial_indices) -> Demonstrations:
        """A new set made of the given trials (in that order)."""
        trial_indices = np.asarray(trial_indices, dtype=np.int64)
        pieces = [self.trial(int(k)) for k in trial_indices]
        lengths = [len(p[0]) for p in pieces]
        return Demonstrations(
            observations=np.concatenate([p[0] for p in pieces]) if pieces else np.zeros((0, self.feature_size)),
            actions=np.concatenate([p[1] for p in pieces]) if pieces else np.zeros((0, 3)),
            offsets=np.concatenate([[0], np.cumsum(lengths)]),
            outcomes=self.outcomes[trial_indices],
            seeds=self.seeds[trial_indices],
            meta=dict(self.meta),
        )

    def split(self, validation_fraction: float, seed: int) -> tuple[Demonstrations, Demonstrations]:
        """Training and validation sets split by whole trials (never inside a trial)."""
        if self.num_trials < 2:
            raise DatasetError(f"need at least 2 trials to split off a validation set, got {self.num_trials}")
        order = np.random.default_rng(seed).permutation(self.num_trials)
        held = min(self.num_trials - 1, max(1, round(validation_fraction * self.num_trials)))
        return self.select(np.sort(order[held:])), self.select(np.sort(order[:held]))

    # -- combining ---------------------------------------------------------------------------------------
    def concatenate(self, other: Demonstrations) -> Demonstrations:
        """This set followed by ``other`` (DAgger's aggregation); feature sizes must agree."""
        if other.feature_size != self.feature_size:
            raise DatasetError(
                f"cannot aggregate demonstrations with {other.feature_size} features onto {self.feature_size}"
            )
        meta = dict(self.meta)
        meta["parts"] = [*self.meta.get("parts", [_provenance(self.meta)]), _provenance(other.meta)]
        meta["samples"], meta["trials"] = len(self) + len(other), self.num_trials + other.num_trials
        return Demonstrations(
            observations=np.concatenate([self.observations, other.observations]),
            actions=np.concatenate([self.actions, other.actions]),
            offsets=np.concatenate([self.offsets, other.offsets[1:] + self.offsets[-1]]),
            outcomes=np.concatenate([self.outcomes, other.outcomes]),
            seeds=np.concatenate([self.seeds, other.seeds]),
            meta=meta,
        )

    # -- disk ----------------------------------------------------------------------------------------------
    def save(self, directory) -> Path:
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        meta = {
            **self.meta,
            "format": FORMAT,
            "version": VERSION,
            "samples": len(self),
            "trials": self.num_trials,
        }
        meta.setdefault("features", {})["size"] = self.feature_size
        np.savez(directory / "arrays.npz", **{name: getattr(self, name) for name in ARRAYS})
        (directory / "meta.json").write_text(json.dumps(meta, indent=2) + "\n")
        self.meta = meta
        return directory


def _provenance(meta: dict) -> dict:
    keys = ("policy", "seed", "samples", "trials", "dagger_iteration", "beta")
    return {key: meta[key] for key in keys if key in meta}


def load(directory) -> Demonstrations:
    """Read a demonstrations directory, checking its format, version and array shapes; any problem
    raises ``DatasetError`` naming the file and what is wrong."""
    directory = Path(directory)
    meta_path, arrays_path = directory / "meta.json", directory / "arrays.npz"
    if not directory.is_dir():
        raise DatasetError(f"{directory}: not a demonstrations directory (it does not exist or is a file)")
    for path in (meta_path, arrays_path):
        if not path.is_file():
            raise DatasetError(
                f"{directory}: missing {path.name} (a demonstrations directory holds meta.json "
                "and arrays.npz, written by `touchline record`)"
            )
    try:
        meta = json.loads(meta_path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise DatasetError(f"{meta_path}: not valid JSON ({error})") from error
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise DatasetError(
            f"{meta_path}: format is {meta.get('format') if isinstance(meta, dict) else None!r}, expected {FORMAT!r}"
        )
    if meta.get("version") != VERSION:
        raise DatasetError(f"{meta_path}: format version {meta.get('version')!r}, this reader knows {VERSION}")
    try:
        with np.load(arrays_path, allow_pickle=False) as archive:
            missing = [name for name in ARRAYS if name not in archive.files]
            if missing:
                raise DatasetError(f"{arrays_path}: missing arrays {', '.join(missing)}")
            arrays = {name: archive[name] for name in ARRAYS}
    except DatasetError:
        raise
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as error:
        raise DatasetError(f"{arrays_path}: cannot be read as a NumPy archive ({error})") from error
    try:
        data = Demonstrations(**arrays, meta=meta)
    except DatasetError as error:
        raise DatasetError(str(error).replace("demonstrations:", f"{directory}:", 1)) from error
    if meta.get("samples") not in (None, len(data)):
        raise DatasetError(f"{directory}: meta.json says {meta['samples']} samples, arrays.npz holds {len(data)}")
    return data
