"""DAgger aggregates: each iteration adds teacher labels on the states the mixture policy visits,
and trains on everything gathered so far; the beta schedule decays from 1."""

import numpy as np
import pytest
import torch

import teachers
from agents.hfo import dagger
from agents.hfo.data import load
from agents.hfo.policy import LearnedPolicy
from agents.hfo.rollout import collect
from agents.hfo.train import TrainConfig, train
from sim.hfo import HFOConfig

torch.set_num_threads(1)


def test_beta_schedules():
    assert [dagger.ExponentialBeta(0.5)(i) for i in range(4)] == [1.0, 0.5, 0.25, 0.125]
    assert [dagger.LinearBeta(4)(i) for i in range(6)] == [1.0, 0.75, 0.5, 0.25, 0.0, 0.0]
    assert dagger.beta_schedule({"schedule": "constant", "beta": 0.3})(7) == 0.3
    with pytest.raises(ValueError, match="unknown beta schedule"):
        dagger.beta_schedule({"schedule": "cosine"})


def test_dagger_grows_the_data_with_teacher_labels_on_learner_states(tmp_path):
    hfo = HFOConfig(seed=21)
    teacher, goalie = teachers.make("teacher"), teachers.make("goalie")
    data = collect(hfo, [teacher, goalie], 400, slots=8)
    cfg = TrainConfig(name="mlp", max_epochs=2, hidden=(16,))
    initial = train(cfg, data, progress=False)
    steps = dagger.run(
        cfg,
        initial,
        data,
        teacher,
        [goalie],
        hfo,
        iterations=2,
        samples=150,
        seed=500,
        schedule=dagger.ConstantBeta(0.0),
        out_dir=tmp_path,
        progress=False,
    )
    assert [(s.added, s.total) for s in steps] == [(150, 550), (150, 700)]
    first, second = load(tmp_path / "mlp_dagger1_data"), load(tmp_path / "mlp_dagger2_data")
    assert len(first) == 550 and len(second) == 700
    # aggregation keeps everything: the original demonstrations, then iteration 1's rows
    assert np.array_equal(second.observations[:550], first.observations)
    assert np.array_equal(first.observations[:400], data.observations)
    added = second.observations[550:]
    # every added row carries the teacher's action for that state
    for observation, action in zip(added, second.actions[550:], strict=True):
        assert tuple(action) == pytest.approx(tuple(teacher.act(observation.astype(np.float64))), abs=1e-4)
    # with beta 0 the states are those the learner (iteration 1's model) reaches by itself
    learner = LearnedPolicy(steps[0].result.model, steps[0].result.encoding, steps[0].result.header)
    alone = collect(hfo.replace(seed=502), [learner, goalie], 150)
    assert np.array_equal(alone.observations, added)
    # ... which are not the teacher's own states
    teacher_states = collect(hfo.replace(seed=502), [teacher, goalie], 150)
    assert not np.array_equal(teacher_states.observations, added)
    assert second.meta["parts"][-1]["dagger_iteration"] == 2


def test_beta_one_replays_the_teacher():
    hfo = HFOConfig(seed=8)
    teacher, goalie = teachers.make("teacher"), teachers.make("goalie")
    data = collect(hfo, [teacher, goalie], 300, slots=4)
    initial = train(TrainConfig(name="mlp", max_epochs=1, hidden=(8,)), data, progress=False)
    learner = LearnedPolicy(initial.model, initial.encoding, initial.header)
    mixed = collect(hfo.replace(seed=99), [learner, goalie], 200, labeler=teacher, beta=1.0)
    demonstrated = collect(hfo.replace(seed=99), [teacher, goalie], 200)
    assert np.array_equal(mixed.observations, demonstrated.observations)
