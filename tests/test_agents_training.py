"""Training: the loss falls on real demonstrations; a task that only memory can solve is solved by
the LSTM and not the MLP; the LSTM's carried hidden state changes what it does; resume continues."""

import numpy as np
import pytest
import torch

import teachers
from agents.hfo.data import Demonstrations
from agents.hfo.policy import LearnedPolicy
from agents.hfo.rollout import collect
from agents.hfo.train import TrainConfig, train
from sim.actions import ActionType
from sim.hfo import HFOConfig

torch.set_num_threads(1)


def test_loss_falls_on_a_small_dataset(tmp_path):
    data = collect(HFOConfig(seed=5), [teachers.make("teacher"), teachers.make("goalie")], 600, slots=8)
    for cfg in (
        TrainConfig(name="mlp", max_epochs=12, patience=100),
        # 600 steps are 6 trials of HFO's placement and physics (9 before): 9 epochs give the LSTM's
        # episodic batches of 2 as many optimiser steps as 6 epochs gave on 9 trials
        TrainConfig(name="lstm", model="lstm", sequences="episodic", batch_size=2, max_epochs=9, patience=100),
    ):
        result = train(cfg, data, out=tmp_path / f"{cfg.name}.pt", progress=False)
        first, last = result.history[0], result.history[-1]
        assert last[1] < 0.5 * first[1], (cfg.name, first, last)  # training loss
        assert last[2] < first[2]  # validation loss


def memory_task(trials: int, length: int, seed: int) -> Demonstrations:
    """A cue (+1 or -1) is visible at the first step only; the demonstrated action at every step is
    DASH after a +1 cue and TURN after a -1 cue: after step 0 only memory can tell them apart."""
    rng = np.random.default_rng(seed)
    cues = rng.choice([-1.0, 1.0], size=trials)
    observations = rng.normal(0.0, 0.3, size=(trials, length, 6)).astype(np.float32)
    observations[:, :, 0] = 0.0
    observations[:, 0, 0] = cues
    kinds = np.where(cues > 0, ActionType.DASH, ActionType.TURN)
    actions = np.zeros((trials, length, 3))
    actions[:, :, 0] = kinds[:, None]
    actions[:, :, 1] = np.where(cues > 0, 50.0, 0.0)[:, None]
    return Demonstrations(
        observations.reshape(-1, 6),
        actions.reshape(-1, 3),
        np.arange(trials + 1) * length,
        np.ones(trials),
        np.arange(trials),
        meta={},
    )


def play_sequences(policy: LearnedPolicy, data: Demonstrations, length: int) -> np.ndarray:
    """Step every trial in lockstep with act_batch (state carried, reset at step 0): (trials, length)."""
    trials = data.num_trials
    observations = data.observations.reshape(trials, length, -1)
    kinds = np.zeros((trials, length))
    for t in range(length):
        kinds[:, t] = policy.act_batch(observations[:, t], np.full(trials, t == 0))[:, 0]
    return kinds


@pytest.fixture(scope="module")
def memory_models():
    data = memory_task(96, 12, seed=1)
    common = {"hidden": (32, 16), "learning_rate": 1e-2, "max_epochs": 80, "patience": 80, "batch_size": 8}
    lstm = train(TrainConfig(name="lstm", model="lstm", sequences="episodic", **common), data, progress=False)
    mlp = train(TrainConfig(name="mlp", **{**common, "batch_size": 32}), data, progress=False)
    return (LearnedPolicy(lstm.model, lstm.encoding, lstm.header), LearnedPolicy(mlp.model, mlp.encoding, mlp.header))


def test_memory_task_is_solved_by_the_lstm_not_the_mlp(memory_models):
    lstm, mlp = memory_models
    test = memory_task(64, 12, seed=2)
    expected = test.actions[:, 0].reshape(64, 12)
    lstm_accuracy = (play_sequences(lstm, test, 12)[:, 1:] == expected[:, 1:]).mean()
    mlp_accuracy = (play_sequences(mlp, test, 12)[:, 1:] == expected[:, 1:]).mean()
    assert lstm_accuracy > 0.95
    assert mlp_accuracy < 0.75  # chance is 0.5: without memory the cue is gone after step 0


def test_carried_hidden_state_changes_predictions_and_resets(memory_models):
    lstm, _ = memory_models
    blank = np.zeros((2, 6), dtype=np.float32)
    first = blank.copy()
    first[:, 0] = [1.0, -1.0]
    lstm.act_batch(first, np.array([True, True]))
    later = lstm.act_batch(blank, np.array([False, False]))
    # the same observation, different histories: different actions
    assert later[0, 0] == ActionType.DASH and later[1, 0] == ActionType.TURN
    # a reset row forgets its history: it now acts as a fresh trial seeing a blank observation
    fresh = lstm.act_batch(blank, np.array([True, False]))
    lstm.reset(None)
    alone = lstm.act(blank[0])
    assert tuple(fresh[0]) == pytest.approx(tuple(alone), abs=1e-4)  # batched and single float32 sums
    assert fresh[1, 0] == ActionType.TURN
    # act() carries its own state through a trial, and reset() clears it
    lstm.reset(None)
    lstm.act(first[0])
    remembered = lstm.act(blank[0])
    lstm.reset(None)
    forgotten = lstm.act(blank[0])
    assert remembered.type == ActionType.DASH
    assert tuple(forgotten) == pytest.approx(tuple(alone), abs=1e-4)


def test_resume_continues_where_training_stopped(tmp_path):
    data = memory_task(24, 6, seed=3)
    cfg = TrainConfig(name="mlp", max_epochs=3, patience=100, hidden=(8,))
    out = tmp_path / "m.pt"
    train(cfg, data, out=out, progress=False)
    resumed = train(cfg.replace(max_epochs=5), data, out=out, resume=True, progress=False)
    straight = train(cfg.replace(max_epochs=5), data, out=tmp_path / "s.pt", progress=False)
    assert [row[0] for row in resumed.history] == [1, 2, 3, 4, 5]
    assert resumed.history[-1][1] == pytest.approx(straight.history[-1][1], rel=1e-5)


def test_bad_training_configs_name_the_problem(tmp_path):
    from agents.hfo.train import load_config
    from sim.params import ConfigError

    with pytest.raises(ConfigError, match=r"unknown key\(s\) modle"):
        TrainConfig.from_mapping({"modle": "lstm"})
    with pytest.raises(ConfigError, match="a mlp trains on samples sequences, got 'episodic'"):
        TrainConfig(sequences="episodic")
    path = tmp_path / "t.toml"
    path.write_text('[train]\nmodel = "lstm"\nsequences = "segmented"\n[traning]\nx = 1\n')
    with pytest.raises(ConfigError, match=r"unknown table\(s\) traning"):
        load_config(path)
