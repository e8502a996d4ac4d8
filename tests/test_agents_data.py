"""Demonstrations: recording gives exactly the samples asked, the format round-trips, the loader's
views, and broken directories give errors that name the problem."""

import json

import numpy as np
import pytest

import teachers
from agents.hfo.data import DatasetError, Demonstrations, load
from agents.hfo.rollout import collect
from sim.hfo import HFOConfig, Outcome


@pytest.fixture(scope="module")
def recorded():
    return collect(HFOConfig(seed=3), [teachers.make("teacher"), teachers.make("goalie")], 700, slots=8)


def test_recording_has_exactly_the_samples_and_teacher_actions(recorded):
    assert len(recorded) == 700
    assert recorded.offsets[-1] == 700 and recorded.num_trials == len(recorded.outcomes) > 3
    teacher = teachers.make("teacher")
    for observation, action in zip(recorded.observations[::37], recorded.actions[::37], strict=True):
        assert tuple(action) == pytest.approx(tuple(teacher.act(observation.astype(np.float64))), abs=1e-4)
    # whole trials end with an outcome; only the last may be cut by the budget
    assert all(outcome != Outcome.IN_GAME for outcome in recorded.outcomes[:-1])
    assert recorded.meta["features"]["size"] == 68 and recorded.meta["hfo"]["defense"] == 1


def test_round_trip_and_views(recorded, tmp_path):
    recorded.save(tmp_path / "demo")
    loaded = load(tmp_path / "demo")
    assert np.array_equal(loaded.observations, recorded.observations)
    assert np.array_equal(loaded.actions, recorded.actions)
    assert np.array_equal(loaded.seeds, recorded.seeds)
    trials = list(loaded.trials())
    assert [len(o) for o, _ in trials] == list(loaded.lengths)
    segments = list(loaded.segments(80))
    assert [len(o) for o, _ in segments] == [80] * 8 + [60]
    assert np.array_equal(np.concatenate([o for o, _ in segments]), loaded.observations)
    shuffled, _ = loaded.samples(np.random.default_rng(0))
    assert not np.array_equal(shuffled, loaded.observations)
    assert np.array_equal(np.sort(shuffled, axis=0), np.sort(loaded.observations, axis=0))
    training, validation = loaded.split(0.25, seed=1)
    assert len(training) + len(validation) == len(loaded) and validation.num_trials >= 1


def _write(tmp_path, **changes):
    base = Demonstrations(np.zeros((5, 4)), np.zeros((5, 3)), [0, 2, 5], [1, 2], [7, 8], meta={})
    directory = base.save(tmp_path / "d")
    arrays = dict(np.load(directory / "arrays.npz"))
    arrays.update({k: v for k, v in changes.items() if k != "meta"})
    np.savez(directory / "arrays.npz", **arrays)
    if "meta" in changes:
        meta = json.loads((directory / "meta.json").read_text())
        meta.update(changes["meta"])
        (directory / "meta.json").write_text(json.dumps(meta))
    return directory


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"offsets": np.array([0, 2, 4])}, "offsets must run from 0 to the sample count 5"),
        ({"observations": np.full((5, 4), np.nan)}, "NaN"),
        ({"actions": np.zeros((4, 3))}, "actions must have shape (5, 3)"),
        ({"meta": {"format": "something-else"}}, "expected 'touchline-demonstrations'"),
        ({"meta": {"version": 9}}, "format version 9"),
        ({"meta": {"features": {"size": 68}}}, "meta.json says 68 features but observations have 4"),
    ],
)
def test_bad_datasets_name_the_problem(tmp_path, changes, message):
    directory = _write(tmp_path, **changes)
    with pytest.raises(DatasetError, match=None) as caught:
        load(directory)
    assert message in str(caught.value) and str(directory) in str(caught.value)


def test_missing_or_corrupt_files(tmp_path):
    with pytest.raises(DatasetError, match="not a demonstrations directory"):
        load(tmp_path / "nowhere")
    directory = _write(tmp_path)
    (directory / "arrays.npz").write_bytes(b"not a zip")
    with pytest.raises(DatasetError, match="cannot be read as a NumPy archive"):
        load(directory)
    (directory / "meta.json").unlink()
    with pytest.raises(DatasetError, match="missing meta.json"):
        load(directory)


def test_cached_demonstrations_are_recorded_again_when_the_teacher_changes(tmp_path):
    from agents.hfo.reproduce import ReproduceConfig, demonstrations

    rc = ReproduceConfig(work_dir=str(tmp_path), samples=150, demo_seed=5)
    said = []
    first, _ = demonstrations(rc, teachers.make("teacher"), teachers.make("goalie"), said.append)
    again, _ = demonstrations(rc, teachers.make("teacher"), teachers.make("goalie"), said.append)
    assert len(said) == 1 and np.array_equal(first.actions, again.actions)  # the cache was read
    changed = teachers.make("teacher")
    changed.shoot_proximity = 0.3  # shoots from much further away: other actions in the same states
    other, _ = demonstrations(rc, changed, teachers.make("goalie"), said.append)
    assert "changed" in said[1] and len(said) == 3
    assert other.meta["teacher"].endswith("('shoot_proximity', 0.3)]")
