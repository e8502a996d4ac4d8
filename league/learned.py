"""Learned participants: ``learned = "mlp" | "lstm" | "dagger"`` in a tournament file.

The agents are the ones ``agents.hfo.zoo.default_agents`` provides: the shuffled MLP, the
episodic LSTM and the shuffled MLP after three DAgger iterations, trained from fresh teacher
demonstrations on first use and cached in a directory; later runs read them back (agents.hfo
decides when a cached file is still valid). Nothing here trains: this module only asks for them.

The tournament process resolves every learned participant to its checkpoint once, before any
trial is played (``resolve``), so parallel workers never train the same agent twice; a worker only
loads the file (``learned_policy(name, checkpoint=path)``). The ``[learned]`` table of a tournament
file sets where the cache is and how many demonstrations the agents learn from::

    [learned]
    cache = "../../runs/agents"   # relative to the tournament file (default: runs/agents in the cwd)
    samples = 20000               # teacher demonstrations (agents.hfo's default)
    seed = 101                    # HFO seed of the demonstrations
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

from agents.hfo.zoo import DEFAULT_AGENTS
from sim.params import ConfigError

AGENTS = tuple(DEFAULT_AGENTS)  #: the names a ``learned = NAME`` participant may use
DEFAULT_CACHE = "runs/agents"
DEFAULT_SAMPLES = 20000
DEFAULT_SEED = 101


@dataclass(frozen=True)
class LearnedSettings:
    """Where the learned agents are cached and what they are trained from (``[learned]``)."""

    cache: str = DEFAULT_CACHE  #: cache directory (agents.hfo's layout: data/, models/)
    samples: int = DEFAULT_SAMPLES  #: teacher demonstrations recorded for the first training
    seed: int = DEFAULT_SEED  #: HFO seed of the demonstrations


def check_name(name: str) -> None:
    if name not in AGENTS:
        raise ConfigError(
            f"unknown learned agent {name!r} (known: {', '.join(AGENTS)}); a file of your own is checkpoint = PATH"
        )


def _quiet(message: str) -> None:
    pass


def resolve(
    names: Iterable[str], settings: LearnedSettings | None = None, *, log: Callable[[str], None] = print
) -> dict[str, Path]:
    """Checkpoint paths of the named learned agents, training and caching them on first use."""
    names = list(dict.fromkeys(names))
    for name in names:
        check_name(name)
    if not names:
        return {}
    settings = settings or LearnedSettings()
    from agents.hfo.zoo import default_agents

    paths = default_agents(settings.cache, samples=settings.samples, seed=settings.seed, log=log)
    return {name: Path(paths[name]) for name in names}


def learned_policy(name: str, checkpoint: str | Path | None = None, *, settings: LearnedSettings | None = None):
    """A learned agent as a ``sim.policy.Policy``: from ``checkpoint`` if given (as the tournament's
    workers are), otherwise resolved (and trained on first use) in ``settings.cache``."""
    import torch

    from agents.policies import resolve_policy

    check_name(name)
    torch.set_num_threads(1)  # one worker process per core: more threads only contend
    path = Path(checkpoint) if checkpoint is not None else resolve([name], settings, log=_quiet)[name]
    return resolve_policy(str(path), name=name)


__all__ = ["AGENTS", "LearnedSettings", "learned_policy", "resolve"]
