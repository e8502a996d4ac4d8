"""The default agent zoo: the learned HFO agents the default tournament plays (``league.learned``),
trained with the experiment's own steps (``agents.hfo.reproduce``) and cached."""

from __future__ import annotations

from pathlib import Path

#: agent name -> the experiment's method it is
DEFAULT_AGENTS = {"mlp": "mlp_shuffled", "lstm": "lstm_episodic", "dagger": "mlp_shuffled_dagger3"}


def default_agents(
    cache_dir="runs/agents", *, samples: int = 20000, seed: int = 101, teacher=None, goalie=None, log=print
) -> dict[str, Path]:
    """Checkpoints of the default tournament's learned agents, trained once and then read from
    ``cache_dir``: ``mlp`` (the shuffled MLP), ``lstm`` (the episodic LSTM) and ``dagger`` (the
    shuffled MLP after 3 DAgger iterations). Load one with ``agents.policies.resolve_policy``."""
    import torch  # here: naming the agents (DEFAULT_AGENTS) needs no torch

    from agents.hfo import dagger
    from agents.hfo.reproduce import ReproduceConfig, demonstrations, method_configs, trained
    from sim.hfo import HFOConfig

    if teacher is None or goalie is None:
        import teachers  # the teacher records and labels the data

        teacher = teacher or teachers.make("teacher")
        goalie = goalie or teachers.make("goalie")
    torch.set_num_threads(1)
    rc = ReproduceConfig(work_dir=str(cache_dir), samples=samples, demo_seed=seed, thesis_encoding=False)
    models = Path(cache_dir) / "models"
    data, _ = demonstrations(rc, teacher, goalie, log)
    configs = method_configs(rc)
    base = {
        name: trained(configs[name], data, models / f"{name}.pt", log) for name in ("mlp_shuffled", "lstm_episodic")
    }
    dagger.run(
        configs["mlp_shuffled"].replace(out=str(models / "mlp_shuffled.pt")),
        base["mlp_shuffled"],
        data,
        teacher,
        [goalie],
        HFOConfig(offense=1, defense=1),
        iterations=3,
        samples=rc.dagger_samples,
        seed=rc.dagger_seed,
        schedule=dagger.ExponentialBeta(rc.beta_decay),
        out_dir=models,
        reuse=True,
    )
    return {agent: models / f"{name}.pt" for agent, name in DEFAULT_AGENTS.items()}


__all__ = ["DEFAULT_AGENTS", "default_agents"]
