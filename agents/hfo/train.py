"""Supervised imitation: fit an MLP or a stacked LSTM to demonstrations.

Reading order: the config, the batches (samples, whole trials, segments), the loop (Adam, early
stopping on a validation split of whole trials, a checkpoint every epoch, resume).

Batches by ``sequences``:
- ``samples`` (MLP): single rows, reshuffled every epoch when ``shuffle`` is on, else always in
  recording order (consecutive, strongly correlated rows: the thesis's "not shuffled" MLP);
- ``episodic`` (LSTM): whole trials, padded to the longest in the batch; padded steps are masked
  out of the loss; the hidden state starts from zeros at the first step of every trial;
- ``segmented`` (LSTM): all trials concatenated and re-cut into ``segment_length``-step segments
  (the thesis's variant; segments cross trial boundaries).
The loss is on every (unpadded) step. LSTMs are validated on whole validation trials, the way they
play; the MLP on validation rows.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from agents.hfo import checkpoint
from agents.hfo.data import Demonstrations
from agents.hfo.encoding import make_encoding
from agents.hfo.models import make_model
from sim.config import ConfigError, check_ranges, from_mapping, load_toml, ranged
from sim.hfo import HFOConfig

SEQUENCES = ("samples", "episodic", "segmented")
#: config keys that may change between a run and its resumption
RESUMABLE = ("max_epochs", "patience", "time_limit", "threads", "out", "data")


@dataclass(frozen=True)
class TrainConfig:
    """A training run (the ``[train]`` table of a training TOML file)."""

    name: str = "mlp"  #: the policy's name in tables
    model: str = "mlp"  #: "mlp" or "lstm"
    encoding: str = "typed"  #: "typed" (type classifier + parameter regressor) or "thesis" (6 outputs)
    sequences: str = "samples"  #: "samples" (MLP), "episodic" or "segmented" (LSTM)
    shuffle: bool = True  #: reshuffle samples (or sequences) every epoch
    segment_length: int = ranged(80, ">= 1")  #: steps per segment for sequences = "segmented"
    hidden: tuple[int, ...] = (100, 50)  #: hidden widths
    learning_rate: float = ranged(1e-3, "> 0")  #: Adam's step size (the thesis: 1e-4 for 1500 epochs)
    #: halve the step size after this many epochs without a better validation loss (0: never)
    lr_decay_patience: int = ranged(5, ">= 0")
    parameter_weight: float = ranged(1.0, ">= 0")  #: typed encoding: weight of the regressed parameters
    batch_size: int = ranged(64, ">= 1")  #: rows per batch (samples) or sequences per batch (LSTM)
    max_epochs: int = ranged(200, ">= 1")
    patience: int = ranged(15, ">= 1")  #: stop after this many epochs without a better validation loss
    validation_fraction: float = ranged(0.1, "(0, 1)")  #: share of whole trials held out
    time_limit: float = ranged(300.0, "> 0")  #: seconds; training stops after the epoch that passes it
    seed: int = ranged(0, ">= 0")
    threads: int = ranged(1, ">= 1")  #: torch threads (1 on a shared machine)
    data: str = ""  #: demonstrations directory
    out: str = ""  #: checkpoint file

    def __post_init__(self):
        object.__setattr__(self, "hidden", tuple(int(h) for h in self.hidden))
        problems = check_ranges(self)
        if self.model not in ("mlp", "lstm"):
            problems.append(f"model must be 'mlp' or 'lstm', got {self.model!r}")
        if self.sequences not in SEQUENCES:
            problems.append(f"sequences must be one of {SEQUENCES}, got {self.sequences!r}")
        elif (self.model == "mlp") != (self.sequences == "samples"):
            problems.append(
                f"a {self.model} trains on {'samples' if self.model == 'mlp' else 'episodic or segmented'}"
                f" sequences, got {self.sequences!r}"
            )
        if self.encoding not in ("typed", "thesis"):
            problems.append(f"encoding must be 'typed' or 'thesis', got {self.encoding!r}")
        if not self.hidden or min(self.hidden) < 1:
            problems.append(f"hidden must list one or more widths >= 1, got {list(self.hidden)}")
        if problems:
            raise ConfigError("train config: " + "; ".join(problems))

    def replace(self, **changes) -> TrainConfig:
        return TrainConfig(**{**asdict(self), **changes})

    @classmethod
    def from_mapping(cls, values: dict, where: str = "[train]") -> TrainConfig:
        return from_mapping(cls, values, where)


@dataclass(frozen=True)
class TrainFile:
    """A training TOML file: ``[train]``, and for DAgger ``[dagger]`` and ``[hfo]``."""

    train: TrainConfig
    #: the ``[dagger]`` table (``agents.hfo.dagger.DaggerConfig`` reads it), None without one
    dagger: dict | None
    #: the ``[hfo]`` table: the trials DAgger plays, always 1v1 (the seat the demonstrations record)
    hfo: HFOConfig


def load_config(path) -> TrainFile:
    """Read a training file; relative ``data`` and ``out`` paths are taken relative to the current
    directory. DAgger plays the learner in the offense seat against the goalie, as ``touchline
    record`` records it: an ``[hfo]`` table with other team sizes is refused."""
    document = load_toml(path, tables=("train", "dagger", "hfo"))
    if "train" not in document:
        raise ConfigError(f"{path}: no [train] table")
    hfo = HFOConfig.from_mapping(document.get("hfo", {}), f"{path} [hfo]")
    if (hfo.offense, hfo.defense) != (1, 1):
        raise ConfigError(
            f"{path} [hfo]: offense = {hfo.offense}, defense = {hfo.defense}: DAgger plays the learner against "
            "the goalie (1v1, the seat its demonstrations were recorded in); leave offense and defense out"
        )
    dagger = document.get("dagger")
    if dagger is not None and not isinstance(dagger, dict):
        raise ConfigError(f"{path} [dagger]: must be a table, got {dagger!r}")
    return TrainFile(TrainConfig.from_mapping(document["train"], f"{path} [train]"), dagger, hfo)


# -- batches --------------------------------------------------------------------------------------------
def _pad(pieces: list[tuple[np.ndarray, np.ndarray]]):
    """Sequences -> (B, T, F) inputs, (B, T, K) targets and a (B, T) mask of real steps."""
    longest = max(len(x) for x, _ in pieces)
    inputs = np.zeros((len(pieces), longest, pieces[0][0].shape[1]), dtype=np.float32)
    targets = np.zeros((len(pieces), longest, pieces[0][1].shape[1]), dtype=np.float32)
    mask = np.zeros((len(pieces), longest), dtype=bool)
    for row, (x, y) in enumerate(pieces):
        inputs[row, : len(x)], targets[row, : len(y)], mask[row, : len(x)] = x, y, True
    return torch.from_numpy(inputs), torch.from_numpy(targets), torch.from_numpy(mask)


class Batches:
    """Encoded batches of one data set for one config; ``epoch(k)`` yields (inputs, targets, mask)."""

    def __init__(self, cfg: TrainConfig, data: Demonstrations, encoding, *, validation: bool = False):
        self.cfg = cfg
        targets = encoding.encode(data.actions)
        mode = cfg.sequences
        if validation and mode == "segmented":
            mode = "episodic"  # judged the way it plays: whole trials, state from zeros
        self.mode = mode
        if mode == "samples":
            self.inputs, self.targets = torch.from_numpy(data.observations), torch.from_numpy(targets)
            self.count = len(data)
        else:
            if mode == "episodic":
                bounds = list(zip(data.offsets[:-1], data.offsets[1:], strict=True))
            else:
                edges = list(range(0, len(data), cfg.segment_length)) + [len(data)]
                bounds = list(zip(edges[:-1], edges[1:], strict=True))
            self.pieces = [(data.observations[a:b], targets[a:b]) for a, b in bounds]
            self.count = len(self.pieces)
        self.steps = len(data)

    def epoch(self, number: int, shuffle: bool):
        size = self.cfg.batch_size
        order = (
            np.random.default_rng([self.cfg.seed, number]).permutation(self.count) if shuffle else np.arange(self.count)
        )
        for start in range(0, self.count, size):
            chosen = order[start : start + size]
            if self.mode == "samples":
                index = torch.from_numpy(chosen)
                yield self.inputs[index], self.targets[index], None
            else:
                yield _pad([self.pieces[k] for k in chosen])

    def __len__(self) -> int:
        return math.ceil(self.count / self.cfg.batch_size)


# -- the loop ---------------------------------------------------------------------------------------------
@dataclass
class TrainResult:
    model: torch.nn.Module
    encoding: object
    header: dict
    epochs: int
    best_epoch: int
    best_validation: float
    seconds: float
    stopped: str
    history: list = field(default_factory=list)


def header_for(cfg: TrainConfig, data: Demonstrations, encoding) -> dict:
    features = dict(data.meta.get("features", {}))
    features["size"] = data.feature_size
    return {
        "name": cfg.name,
        "model": cfg.model,
        "hidden": list(cfg.hidden),
        "input_size": data.feature_size,
        "output_size": encoding.output_size,
        "encoding": cfg.encoding,
        "features": features,
        "train": {**asdict(cfg), "hidden": list(cfg.hidden)},
        "data": {
            "samples": len(data),
            "trials": data.num_trials,
            "policy": data.meta.get("policy"),
            "seed": data.meta.get("seed"),
            "parts": data.meta.get("parts"),
        },
    }


def _loss(model, encoding, inputs, targets, mask):
    outputs, _ = model(inputs)
    return encoding.loss(outputs, targets, mask)


def train(
    cfg: TrainConfig,
    data: Demonstrations,
    *,
    out=None,
    init_weights: dict | None = None,
    resume: bool = False,
    progress: bool = True,
    extra_header: dict | None = None,
) -> TrainResult:
    """Train on ``data`` (split by trial into training and validation sets); write a checkpoint to
    ``out`` (default ``cfg.out``) after every epoch; with ``resume`` continue from that file's
    training state. The best weights by validation loss are kept."""
    torch.set_num_threads(max(1, cfg.threads))
    out = Path(out or cfg.out) if (out or cfg.out) else None
    encoding = make_encoding(cfg.encoding, cfg.parameter_weight)
    training_set, validation_set = data.split(cfg.validation_fraction, cfg.seed)
    header = {**header_for(cfg, data, encoding), **(extra_header or {})}
    torch.manual_seed(cfg.seed)
    model = make_model(cfg.model, data.feature_size, encoding.output_size, cfg.hidden)
    if init_weights is not None:
        model.load_state_dict(init_weights)
    optimizer = torch.optim.Adam(model.parameters(), lr=cfg.learning_rate)
    scheduler = (
        torch.optim.lr_scheduler.ReduceLROnPlateau(optimizer, factor=0.5, patience=cfg.lr_decay_patience)
        if cfg.lr_decay_patience > 0
        else None
    )
    history, epoch, best, best_epoch, bad_epochs = [], 0, math.inf, 0, 0
    best_weights = {k: v.clone() for k, v in model.state_dict().items()}
    spent = 0.0
    if resume and out is not None and out.is_file():
        payload = checkpoint.read(out)
        stored = payload["header"].get("train", {})
        changed = sorted(
            key for key in header["train"] if key not in RESUMABLE and stored.get(key) != header["train"][key]
        )
        if changed or payload["header"].get("data") != header["data"]:
            what = f"config keys {', '.join(changed)} differ" if changed else "the data set differs"
            raise checkpoint.CheckpointError(f"{out}: cannot resume: {what}")
        state = payload.get("training")
        if state is None:
            raise checkpoint.CheckpointError(f"{out}: cannot resume: it holds no training state")
        model.load_state_dict(state["current"])
        optimizer.load_state_dict(state["optimizer"])
        if scheduler is not None and "scheduler" in state:
            scheduler.load_state_dict(state["scheduler"])
        epoch, best, best_epoch, bad_epochs = (
            int(state["epoch"]),
            float(state["best"]),
            int(state["best_epoch"]),
            int(state["bad_epochs"]),
        )
        history, spent = list(state["history"]), float(state["seconds"])
        best_weights = payload["weights"]
    train_batches = Batches(cfg, training_set, encoding)
    validation_batches = Batches(cfg, validation_set, encoding, validation=True)
    started = time.perf_counter() - spent
    stopped = "max_epochs"
    # disable=None: no bar when stderr is not a terminal (logs, CI), where every refresh would be a line
    bar = tqdm(
        total=cfg.max_epochs, initial=epoch, desc=cfg.name, unit="epoch", disable=not progress or None, leave=False
    )

    def save(seconds: float) -> None:
        """The checkpoint as training stands now (read at call time: after every epoch, at the end)."""
        if out is not None:
            progress = dict(
                epoch=epoch, best=best, best_epoch=best_epoch, bad_epochs=bad_epochs, history=history, seconds=seconds
            )
            _save(out, header, best_weights, model, optimizer, scheduler, progress)

    while epoch < cfg.max_epochs:
        if bad_epochs >= cfg.patience:
            stopped = "early_stopping"
            break
        if time.perf_counter() - started > cfg.time_limit:
            stopped = "time_limit"
            break
        model.train()
        total, weight = 0.0, 0
        for inputs, targets, mask in train_batches.epoch(epoch, cfg.shuffle):
            loss = _loss(model, encoding, inputs, targets, mask)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            steps = int(mask.sum()) if mask is not None else len(inputs)
            total, weight = total + loss.item() * steps, weight + steps
        model.eval()
        with torch.no_grad():
            v_total, v_weight = 0.0, 0
            for inputs, targets, mask in validation_batches.epoch(0, False):
                steps = int(mask.sum()) if mask is not None else len(inputs)
                v_total += float(_loss(model, encoding, inputs, targets, mask)) * steps
                v_weight += steps
        epoch += 1
        train_loss, validation_loss = total / max(weight, 1), v_total / max(v_weight, 1)
        history.append([epoch, train_loss, validation_loss])
        if scheduler is not None:
            scheduler.step(validation_loss)
        if validation_loss < best - 1e-6:
            best, best_epoch, bad_epochs = validation_loss, epoch, 0
            best_weights = {k: v.clone() for k, v in model.state_dict().items()}
        else:
            bad_epochs += 1
        bar.update(1)
        bar.set_postfix(train=f"{train_loss:.4f}", val=f"{validation_loss:.4f}", best=best_epoch)
        save(time.perf_counter() - started)
    bar.close()
    seconds = time.perf_counter() - started
    model.load_state_dict(best_weights)
    model.eval()
    header["metrics"] = {
        "epochs": epoch,
        "best_epoch": best_epoch,
        "best_validation_loss": best,
        "seconds": round(seconds, 2),
        "stopped": stopped,
        "train_samples": len(training_set),
        "validation_samples": len(validation_set),
    }
    save(seconds)
    return TrainResult(model, encoding, header, epoch, best_epoch, best, seconds, stopped, history)


def _save(out, header, best_weights, model, optimizer, scheduler, progress: dict) -> None:
    training = {**progress, "current": model.state_dict(), "optimizer": optimizer.state_dict()}
    if scheduler is not None:
        training["scheduler"] = scheduler.state_dict()
    checkpoint.save(out, header, best_weights, training)
