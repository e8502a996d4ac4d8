"""DAgger (Ross, Gordon and Bagnell 2011) for the HFO learners.

Iteration 0 is supervised training on the teacher's demonstrations. Iteration ``i >= 1`` plays the
mixture policy (each cycle the teacher's action with probability ``beta(i)``, else the learner's),
labels every visited state with the teacher's action, appends those samples to the whole data set
gathered so far, and trains again on all of it. The beta schedule is injected (a small callable
class), as in the ``imitation`` library's ``BetaSchedule``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

from agents.hfo import checkpoint
from agents.hfo.data import Demonstrations
from agents.hfo.data import load as load_data
from agents.hfo.policy import LearnedPolicy
from agents.hfo.rollout import collect
from agents.hfo.train import TrainConfig, TrainResult, train
from sim.config import ConfigError, check_ranges, from_mapping, ranged
from sim.hfo import HFOConfig
from sim.policy import Policy


class BetaSchedule:
    """``beta(iteration)``: the probability that the teacher acts, for iterations 1, 2, ...
    (iteration 0, the demonstrations, is the teacher alone: beta 1)."""

    def __call__(self, iteration: int) -> float:
        raise NotImplementedError

    def describe(self) -> dict:
        return {"schedule": type(self).__name__}


class ExponentialBeta(BetaSchedule):
    """``decay ** iteration`` (the DAgger paper's ``p^(i-1)`` counted from the demonstrations):
    1, 0.5, 0.25, 0.125 for decay 0.5."""

    def __init__(self, decay: float = 0.5):
        if not 0.0 <= decay <= 1.0:
            raise ConfigError(f"beta decay must be in [0, 1], got {decay}")
        self.decay = decay

    def __call__(self, iteration):
        return float(self.decay**iteration)

    def describe(self):
        return {"schedule": "exponential", "decay": self.decay}


class LinearBeta(BetaSchedule):
    """From 1 at iteration 0 down to 0 at ``rampdown`` iterations, then 0 (``imitation``'s
    ``LinearBetaSchedule``)."""

    def __init__(self, rampdown: int = 4):
        if rampdown < 1:
            raise ConfigError(f"beta rampdown must be >= 1, got {rampdown}")
        self.rampdown = rampdown

    def __call__(self, iteration):
        return float(min(1.0, max(0.0, (self.rampdown - iteration) / self.rampdown)))

    def describe(self):
        return {"schedule": "linear", "rampdown": self.rampdown}


class ConstantBeta(BetaSchedule):
    def __init__(self, beta: float = 0.5):
        if not 0.0 <= beta <= 1.0:
            raise ConfigError(f"beta must be in [0, 1], got {beta}")
        self.beta = beta

    def __call__(self, iteration):
        return self.beta

    def describe(self):
        return {"schedule": "constant", "beta": self.beta}


def beta_schedule(values: dict | None) -> BetaSchedule:
    """A schedule from a TOML table such as ``{schedule = "exponential", decay = 0.5}``."""
    values = dict(values or {"schedule": "exponential"})
    kind = values.pop("schedule", "exponential")
    makers = {"exponential": ExponentialBeta, "linear": LinearBeta, "constant": ConstantBeta}
    if kind not in makers:
        raise ConfigError(f"unknown beta schedule {kind!r}; choose from {', '.join(makers)}")
    try:
        return makers[kind](**values)
    except TypeError as error:
        raise ConfigError(f"beta schedule {kind!r}: {error}") from error


@dataclass(frozen=True)
class DaggerConfig:
    """The ``[dagger]`` table: iterations on top of a trained model."""

    iterations: int = ranged(3, ">= 1")
    samples: int = ranged(5000, ">= 1")  #: teacher-labelled samples added per iteration
    seed: int = ranged(1000, ">= 0")  #: HFO seed of iteration i's trials: seed + i (distinct from the demonstrations)
    warm_start: bool = True  #: continue from the previous iteration's weights (else from scratch)
    beta: dict | None = None  #: the schedule table; default exponential, decay 0.5
    teacher: str = "teacher"

    def __post_init__(self):
        problems = check_ranges(self)
        if problems:
            raise ConfigError("; ".join(problems))

    @classmethod
    def from_mapping(cls, values: dict, where: str = "[dagger]") -> DaggerConfig:
        return from_mapping(cls, values, where)


@dataclass
class DaggerIteration:
    iteration: int
    beta: float
    added: int
    total: int
    result: TrainResult
    checkpoint: Path | None


def run(
    cfg: TrainConfig,
    initial: TrainResult,
    data: Demonstrations,
    teacher: Policy,
    opponents: list[Policy],
    hfo: HFOConfig,
    *,
    iterations: int = 3,
    samples: int = 5000,
    seed: int = 1000,
    schedule: BetaSchedule | None = None,
    warm_start: bool = True,
    out_dir=None,
    progress: bool = True,
    on_iteration: Callable[[DaggerIteration], None] | None = None,
    reuse: bool = False,
) -> list[DaggerIteration]:
    """DAgger iterations 1..``iterations`` starting from ``initial`` (trained on ``data``). Each one
    saves ``<out_dir>/<name>_dagger<i>.pt`` and its aggregated data set ``<name>_dagger<i>_data``;
    with ``reuse`` an iteration whose files match this run (config, beta, samples, seed) is read back
    instead of recomputed."""
    schedule = schedule or ExponentialBeta(0.5)
    out_dir = Path(out_dir) if out_dir is not None else None
    current, aggregated, done = initial, data, []
    for iteration in range(1, iterations + 1):
        beta = schedule(iteration)
        name = f"{cfg.name}_dagger{iteration}"
        out = out_dir / f"{name}.pt" if out_dir is not None else None
        step_cfg = cfg.replace(name=name, out=str(out) if out else "")
        cached = _cached(out, step_cfg, beta, samples, seed + iteration) if reuse else None
        if cached is not None:
            result, aggregated = cached
            added = result.header["dagger"]["added"]
        else:
            learner = LearnedPolicy(current.model, current.encoding, current.header, name=cfg.name)
            # the learner plays seat 0, mixed with the teacher by beta; the teacher labels every state
            new = collect(
                hfo.replace(seed=seed + iteration),
                [learner, *opponents],
                samples,
                labeler=teacher,
                beta=beta,
                meta={
                    "dagger_iteration": iteration,
                    "beta": beta,
                    "played_by": cfg.name,
                    "policy": getattr(teacher, "name", "teacher"),
                },
            )
            aggregated, added = aggregated.concatenate(new), len(new)
            if out_dir is not None:
                aggregated.save(out_dir / f"{name}_data")
            result = train(
                step_cfg,
                aggregated,
                out=out,
                progress=progress,
                init_weights=current.model.state_dict() if warm_start else None,
                extra_header={
                    "dagger": {
                        "iteration": iteration,
                        "beta": beta,
                        "added": added,
                        "total": len(aggregated),
                        "seed": seed + iteration,
                        "samples": samples,
                        **schedule.describe(),
                    }
                },
            )
        record = DaggerIteration(iteration, beta, added, len(aggregated), result, out)
        done.append(record)
        if on_iteration is not None:
            on_iteration(record)
        current = result
    return done


def _cached(out: Path | None, cfg: TrainConfig, beta: float, samples: int, seed: int):
    """A finished iteration's result and aggregated data from disk, if they match this run."""
    if out is None or not out.is_file() or not (out.parent / f"{cfg.name}_data").is_dir():
        return None
    try:
        result = result_from_checkpoint(out)
        aggregated = load_data(out.parent / f"{cfg.name}_data")
    except ConfigError:
        return None
    header = result.header
    stored = header.get("dagger", {})
    same = (
        header.get("train") == {**asdict(cfg), "hidden": list(cfg.hidden)}
        and stored.get("beta") == beta
        and stored.get("samples") == samples
        and stored.get("seed") == seed
        and "metrics" in header
    )
    return (result, aggregated) if same else None


def result_from_checkpoint(path) -> TrainResult:
    """A finished training run read back from its checkpoint (for caches)."""
    model, encoding, header = checkpoint.load(path)
    metrics = header.get("metrics")
    if metrics is None:
        raise checkpoint.CheckpointError(f"{path}: training did not finish (no metrics in the header)")
    return TrainResult(
        model,
        encoding,
        header,
        metrics["epochs"],
        metrics["best_epoch"],
        metrics["best_validation_loss"],
        metrics["seconds"],
        metrics["stopped"],
    )
