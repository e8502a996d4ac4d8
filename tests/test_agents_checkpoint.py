"""Checkpoints: a round trip plays identical actions; broken or mismatched files give errors that
name the mismatch; nothing but tensors and a JSON header is ever unpickled."""

import json
import pickle

import numpy as np
import pytest
import torch

import teachers
from agents.hfo import checkpoint
from agents.hfo.checkpoint import CheckpointError
from agents.hfo.policy import load_policy
from agents.hfo.rollout import collect
from agents.hfo.train import TrainConfig, train
from sim.hfo import HFOConfig
from sim.policy import SeatSpec

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def data():
    return collect(HFOConfig(seed=4), [teachers.make("teacher"), teachers.make("goalie")], 300, slots=4)


@pytest.fixture(scope="module")
def saved(data, tmp_path_factory):
    directory = tmp_path_factory.mktemp("checkpoints")
    paths = {}
    for cfg in (
        TrainConfig(name="mlp", max_epochs=2),
        TrainConfig(name="mlp_thesis", encoding="thesis", max_epochs=2),
        TrainConfig(name="lstm", model="lstm", sequences="episodic", batch_size=2, max_epochs=2),
    ):
        result = train(cfg, data, out=directory / f"{cfg.name}.pt", progress=False)
        paths[cfg.name] = (directory / f"{cfg.name}.pt", result)
    return paths


@pytest.mark.parametrize("name", ["mlp", "mlp_thesis", "lstm"])
def test_round_trip_gives_identical_actions(saved, data, name):
    path, result = saved[name]
    from agents.hfo.policy import LearnedPolicy

    trained = LearnedPolicy(result.model, result.encoding, result.header)
    loaded = load_policy(path)
    assert loaded.header["features"]["size"] == 68 and loaded.header["versions"]["torch"] == torch.__version__
    observations = data.observations[:120].reshape(4, 30, -1)
    for t in range(30):
        starts = np.full(4, t == 0)
        assert np.array_equal(
            trained.act_batch(observations[:, t], starts), loaded.act_batch(observations[:, t], starts)
        )


@pytest.mark.parametrize("name", ["mlp", "mlp_thesis", "lstm"])
def test_one_observation_at_a_time_plays_what_the_batch_plays(saved, data, name):
    """``act`` (numpy, one observation) and ``act_batch`` (torch) play the same trial: the same
    action types and parameters to float32 rounding, the LSTM's state carried through the trial
    and started afresh by ``reset``."""
    path, _ = saved[name]
    single, batch = load_policy(path), load_policy(path)
    spec = HFOConfig().seat_specs()[0]
    observations = data.observations[:60]
    for _ in range(2):  # a second trial: reset starts the state from zeros again
        single.reset(spec, seed=1)
        played = np.array([single.act(observation) for observation in observations])
        expected = np.concatenate(
            [batch.act_batch(observation[None], np.array([t == 0])) for t, observation in enumerate(observations)]
        )
        np.testing.assert_array_equal(played[:, 0], expected[:, 0])
        np.testing.assert_allclose(played[:, 1:], expected[:, 1:], atol=1e-3)
    assert len({tuple(row) for row in played.round(3)}) > 1  # the inputs make the network decide differently
    with pytest.raises(ValueError, match="expects observations of size"):
        single.act(observations[0][:10])


@pytest.mark.filterwarnings("ignore:Detected pickle protocol")
def test_pickled_objects_are_refused(tmp_path):
    path = tmp_path / "evil.pt"
    torch.save(
        {"header": json.dumps({"format": "touchline-hfo-policy"}), "weights": {}, "x": SeatSpec("a", 1, False, 0, 0)},
        path,
    )
    with pytest.raises(CheckpointError, match="refused to load"):
        load_policy(path)
    path.write_bytes(pickle.dumps({"header": "{}"}))
    with pytest.raises(CheckpointError, match=str(path.name)):
        load_policy(path)


def test_broken_and_mismatched_checkpoints(saved, tmp_path):
    path, _ = saved["mlp"]
    payload = checkpoint.read(path)
    with pytest.raises(CheckpointError, match="no such checkpoint"):
        load_policy(tmp_path / "missing.pt")
    truncated = tmp_path / "truncated.pt"
    truncated.write_bytes(path.read_bytes()[:1000])
    with pytest.raises(CheckpointError, match="not a readable checkpoint"):
        load_policy(truncated)

    def rewritten(**header_changes):
        target = tmp_path / "changed.pt"
        torch.save(
            {"header": json.dumps({**payload["header"], **header_changes}), "weights": payload["weights"]}, target
        )
        return target

    with pytest.raises(CheckpointError, match="checkpoint version 7"):
        load_policy(rewritten(version=7))
    with pytest.raises(CheckpointError, match="unknown model 'transformer'"):
        load_policy(rewritten(model="transformer"))
    with pytest.raises(CheckpointError, match=r"shape mismatch net.0.weight \(100, 68\) != \(100, 59\)"):
        load_policy(rewritten(input_size=59))
    with pytest.raises(CheckpointError, match="missing tensors layers"):
        load_policy(rewritten(model="lstm"))
    with pytest.raises(CheckpointError, match="output size 150 does not match the 'thesis' encoding's 6"):
        load_policy(rewritten(encoding="thesis"))


def test_a_seat_with_other_features_is_refused(saved):
    policy = load_policy(saved["lstm"][0])
    two_defenders = HFOConfig(offense=1, defense=2).seat_specs()[0]
    with pytest.raises(CheckpointError, match="trained on 68 features .* this seat observes 77"):
        policy.reset(two_defenders)
    with pytest.raises(ValueError, match="expects observations of size 68"):
        policy.act_batch(np.zeros((3, 59)), np.ones(3, bool))
