"""Navigation agents: the thesis CNN, active imitation's query rule, DQN target updates, shaping."""

import dataclasses
import math

import numpy as np
import pytest
import torch

from agents.navigation.active import QueryLog, entropy, play_with_queries
from agents.navigation.cnn import (
    CNNPolicy,
    collect_demonstrations,
    downsample_frames,
    evaluate_rooms,
    score,
    stack_history,
    train_classifier,
)
from agents.navigation.diagnostics import OUT_OF_VIEW, flag_column, flag_column_bound
from agents.navigation.dqn import DQNConfig, DQNPolicy, Learner, grid_test, train_grid
from agents.navigation.networks import ThesisCNN, frames_tensor, room_frames
from agents.navigation.shaping import CellPotential, fit_potential, shaping_term, teacher_trajectories
from sim.arenas.grid import MOVES, REWARD_OFF_GRID, REWARD_TARGET, GridWorld
from sim.arenas.tasks import RoomAction, RoomArena
from sim.params import ConfigError
from sim.policy import Policy
from teachers.navigation import RoomTeacher

torch.set_num_threads(1)


def test_thesis_cnn_layers_and_output():
    model = ThesisCNN(90, 120)
    convs = [m for m in model.features if isinstance(m, torch.nn.Conv2d)]
    assert [(c.out_channels, c.kernel_size) for c in convs] == [(20, (7, 9)), (50, (5, 5)), (70, (4, 5))]
    assert model.head[0].out_features == 500 and model.head[-1].out_features == 3
    p = model.probabilities(np.zeros((2, 90, 120), np.uint8))
    assert p.shape == (2, 3) and np.allclose(p.sum(axis=1), 1.0)


def test_cnn_overfits_a_tiny_set():
    frames, labels = collect_demonstrations("object", 240, seed=0, downsample=2)
    frames, labels = frames[::20], labels[::20]  # 12 frames from several rounds
    torch.manual_seed(0)
    model = ThesisCNN(45, 60)
    epochs = []
    curve = train_classifier(model, frames, labels, epochs=150, seed=0, batch_size=12, lr=1e-3, progress=epochs.append)
    assert curve.loss[-1] < 0.1 < curve.loss[0]
    assert epochs == list(range(1, 151)) and len(curve.accuracy) == 150 and curve.held_out_loss == []
    predicted = model.probabilities(frames).argmax(axis=1)
    assert np.array_equal(predicted, labels)
    # the held-out figures of the curve are the network's after each epoch on the frames given
    curve = train_classifier(model, frames, labels, epochs=1, seed=0, batch_size=12, lr=0.0, held_out=(frames, labels))
    assert curve.held_out_accuracy == [1.0] == [score(model, frames, labels)[1]]
    assert curve.held_out_loss[0] == pytest.approx(score(model, frames, labels)[0])
    policy = CNNPolicy(model, downsample=1)
    assert isinstance(policy, Policy) and policy.act(frames[0]) == labels[0]


@pytest.mark.parametrize("task", ["flag", "line"])
def test_demonstration_frames_are_the_frames_the_teacher_acted_on(task):
    # no lag between frame and label: replaying the labels from the same rounds, frame i is the picture
    # rendered just before action i, and the teacher asked about that state answers label i
    frames, actions = collect_demonstrations(task, 60, seed=3, downsample=1, memoryless=True)
    arena = RoomArena(task)
    teacher = RoomTeacher(arena, memoryless=True)
    i, round_index = 0, 0
    while i < len(actions):
        arena.reset(np.random.default_rng([3, round_index]))
        round_index += 1
        while not arena.done and i < len(actions):
            assert np.array_equal(arena.observation(), frames[i])
            assert teacher.act(None) == actions[i]
            arena.step(int(actions[i]))
            i += 1


def test_flag_column_places_the_flag_in_the_frame():
    arena = RoomArena("flag")
    arena.reset(np.random.default_rng(2))
    d = arena.flag - arena.position
    arena.heading = math.atan2(d[1], d[0])
    assert flag_column(arena, 60) in (29, 30)  # straight ahead: the middle columns
    arena.heading += math.radians(20)  # the flag now to the right
    assert 30 < flag_column(arena, 60) < 60
    arena.heading += math.pi
    assert flag_column(arena, 60) == OUT_OF_VIEW


def test_the_memoryless_teacher_within_one_turn_is_a_function_of_the_flags_column():
    kwargs = {"downsample": 2, "rounds": 6, "seed": 0}
    old = flag_column_bound(memoryless=False, aim_tolerance_deg=1.5, **kwargs)
    new = flag_column_bound(memoryless=True, aim_tolerance_deg=3.0, **kwargs)
    assert new["bound"] > 0.95 > 0.9 > old["bound"]
    assert new["mixed"] < 0.1 < 0.4 < old["mixed"]
    assert sum(new["actions"]) == new["frames"]


def test_downsample_averages_blocks():
    frames = np.arange(16, dtype=np.uint8).reshape(1, 4, 4)
    assert downsample_frames(frames, 2).tolist() == [[[2, 4], [10, 12]]]


def test_entropy():
    assert entropy(np.ones(3) / 3) == pytest.approx(math.log(3))
    assert entropy(np.array([1.0, 0.0, 0.0])) == pytest.approx(0.0, abs=1e-9)


class RecordingTeacher(Policy):
    def __init__(self):
        self.calls = 0

    def act(self, observation):
        self.calls += 1
        return int(RoomAction.TURN_LEFT)


def test_active_imitation_queries_exactly_above_the_threshold():
    arena = RoomArena("flag", max_frames=40)
    arena.reset(np.random.default_rng(0))
    performed = []
    step = arena.step
    arena.step = lambda action: performed.append(action) or step(action)
    confident = np.array([0.98, 0.01, 0.01])  # argmax FORWARD, entropy ~0.11
    unsure = np.array([0.2, 0.5, 0.3])  # entropy ~1.03
    threshold = float(entropy(np.array([0.8, 0.1, 0.1])))  # ~0.64
    boundary = np.array([0.8, 0.1, 0.1])  # exactly at the threshold: not queried
    schedule = [unsure if i % 3 == 0 else (boundary if i % 3 == 1 else confident) for i in range(40)]
    calls = iter(schedule)
    teacher = RecordingTeacher()
    log = play_with_queries(
        arena, lambda frame: next(calls), teacher, threshold=threshold, log=QueryLog(), stop_loops=False
    )
    expected = [i for i in range(log.steps) if i % 3 == 0]
    assert log.queried_steps == expected
    assert teacher.calls == log.queries == len(expected) == len(log.frames)
    assert all(a == RoomAction.TURN_LEFT for a in log.actions)
    assert all(
        performed[i] == (RoomAction.TURN_LEFT if i % 3 == 0 else RoomAction.FORWARD) for i in range(len(performed))
    )


def test_active_play_stops_a_confident_loop():
    arena = RoomArena("flag")
    arena.reset(np.random.default_rng(1))
    d = arena.flag - arena.position
    arena.heading = float(np.arctan2(d[1], d[0])) + np.pi  # facing away: turning left passes the flag by
    turning = np.array([0.01, 0.98, 0.01])  # confidently TURN_LEFT, never queries
    log = play_with_queries(arena, lambda frame: turning, RecordingTeacher(), threshold=0.5)
    assert log.queries == 0 and arena.outcome == "time"
    assert log.steps == 120  # a full turn of 3-degree steps brings back the first pose


def test_fixed_target_update_copies_on_its_period_only():
    learner = Learner(4, DQNConfig(target="fixed", target_period=3))
    for step in range(1, 10):
        learner.step_done(step)
    assert learner.target_updates == 3


def test_adaptive_target_update_copies_when_the_loss_is_small():
    learner = Learner(4, DQNConfig(target="adaptive", adaptive_threshold=0.02, gamma=0.0))
    x = frames_tensor(np.zeros((4, 84, 84), np.uint8))
    with torch.no_grad():
        q = learner.q(x)[:, 0]
    actions = torch.zeros(4, dtype=torch.long)
    learner.update(x, actions, q.clone(), x, torch.ones(4))  # targets equal Q: loss ~0
    assert learner.target_updates == 1
    learner.update(x, actions, q + 5.0, x, torch.ones(4))  # a large error: no copy
    assert learner.target_updates == 1
    with pytest.raises(ConfigError, match="target must be 'fixed' or 'adaptive'"):
        DQNConfig(target="sometimes")


def test_grid_test_stops_a_looping_greedy_policy():
    learner = Learner(4, DQNConfig())
    for p in learner.q.parameters():
        torch.nn.init.zeros_(p)
    images = frames_tensor(np.stack([GridWorld(5).cell_image(c) for c in range(1, 26)]))
    assert grid_test(5, learner, images) is False  # all-equal Q: always UP, bumps the top wall


def test_train_grid_scores_the_successful_test_rounds_so_far():
    # no update before the last step: every epoch's greedy test round is the untrained network's,
    # which solves the 2 x 2 grid for seed 2 and not for seed 0 (built alone, seeded the same)
    world = GridWorld(2)
    images = frames_tensor(np.stack([world.cell_image(c) for c in range(1, world.cells + 1)]))
    for seed, solved in ((0, False), (2, True)):
        cfg = DQNConfig(steps=60, learning_starts=61, batch_size=8, seed=seed)
        assert grid_test(2, Learner(4, cfg), images) is solved
        assert train_grid(2, cfg, epoch_steps=20)["scores"] == ([1, 2, 3] if solved else [0, 0, 0])
    # training: one score per epoch, each a success more or not
    result = train_grid(3, DQNConfig(steps=60, learning_starts=20, batch_size=8), epoch_steps=20)
    assert len(result["scores"]) == 3 and set(np.diff([0, *result["scores"]])) <= {0, 1}
    assert result["final_loss"] is not None


def test_bad_dqn_settings_are_refused_naming_the_setting():
    for bad, message in (
        ({"steps": 0}, "steps must be an integer >= 1"),
        ({"gamma": 1.5}, "gamma must be a number in"),
        ({"target_period": 2.5}, "target_period must be an integer"),
        ({"lr": -1.0}, "lr must be a number"),
    ):
        with pytest.raises(ConfigError, match=message):
            DQNConfig(**bad)


def test_train_grid_adds_the_shaping_term_of_every_transition():
    calls = []

    def shaping(cell, next_cell, terminated, gamma):
        calls.append((cell, next_cell, bool(terminated), gamma))
        return 0.0

    cfg = DQNConfig(steps=40, learning_starts=20, batch_size=8, gamma=0.9)
    plain = train_grid(3, cfg, epoch_steps=20)
    shaped = train_grid(3, cfg, epoch_steps=20, shaping=shaping)
    assert len(calls) == cfg.steps and {gamma for *_, gamma in calls} == {0.9}
    world = GridWorld(3)
    assert all(1 <= cell <= world.cells and 1 <= after <= world.cells for cell, after, _, _ in calls)
    assert shaped == plain  # a zero term changes nothing


def test_room_frames_are_84_square():
    assert room_frames(np.zeros((2, 90, 120), np.uint8)).shape == (2, 84, 84)


def _optimal_q(world: GridWorld, gamma: float, potential: np.ndarray | None) -> np.ndarray:
    """Exact value iteration on the grid's MDP (rewards as GridWorld gives them, plus shaping)."""
    cells = world.cells
    q = np.zeros((cells + 1, 4))
    for _ in range(2000):
        v = q.max(axis=1)
        new = np.zeros_like(q)
        for cell in range(1, cells + 1):
            if cell == world.target_cell:
                continue  # terminal
            column, row = world.cell_position(cell)
            for a, (dc, dr) in enumerate(MOVES):
                c2, r2 = column + dc, row + dr
                if 0 <= c2 < world.size and 0 <= r2 < world.size:
                    nxt = world.cell_number((c2, r2))
                    reward = REWARD_TARGET if nxt == world.target_cell else 0.0
                else:
                    nxt, reward = cell, REWARD_OFF_GRID
                terminated = nxt == world.target_cell
                if potential is not None:
                    reward += shaping_term(potential[cell], potential[nxt], np.array(terminated), gamma)
                new[cell, a] = reward + (0.0 if terminated else gamma * v[nxt])
        if np.abs(new - q).max() < 1e-12:
            break
        q = new
    return q[1:]


def test_shaping_leaves_the_optimal_policy_unchanged_on_a_tiny_grid():
    world = GridWorld(3, start=1, target=6)
    gamma = 0.9
    rng = np.random.default_rng(0)
    potential = np.concatenate([[0.0], rng.normal(0, 3, world.cells)])  # an arbitrary, large potential
    q = _optimal_q(world, gamma, None)
    shaped = _optimal_q(world, gamma, potential)
    for cell in range(1, world.cells + 1):
        if cell == world.target_cell:
            continue
        # Ng et al.: Q_shaped(s, a) = Q(s, a) - Phi(s), so the ordering of actions is the same.
        assert np.allclose(shaped[cell - 1], q[cell - 1] - potential[cell], atol=1e-8)
        best = set(np.flatnonzero(np.isclose(q[cell - 1], q[cell - 1].max())))
        best_shaped = set(np.flatnonzero(np.isclose(shaped[cell - 1], shaped[cell - 1].max())))
        assert best == best_shaped


def test_potential_is_fitted_on_teacher_actions():
    world = GridWorld(3)
    frames, targets = teacher_trajectories(world, 3, seed=0)
    assert frames.shape[1:] == (84, 84) and np.allclose(targets.sum(axis=1), 1.0)
    model = fit_potential(frames, targets, updates=40, seed=0)
    values = CellPotential(model, GridWorld(3)).values
    assert values.shape == (9,) and np.isfinite(values).all()


def test_dqn_policy_plays_grid_and_room_frames_through_the_policy_interface():
    import gymnasium as gym

    import teachers  # noqa: F401 - registers the ids

    policy = DQNPolicy(Learner(3, DQNConfig()).q)
    policy.reset(None, seed=0)
    for env_id in ("touchline/Grid5-v0", "touchline/RoomFlag-v0"):
        env = gym.make(env_id)
        observation, _ = env.reset(seed=0)
        action = policy.act(observation)
        assert isinstance(action, int) and 0 <= action < 3
        env.step(action)


def test_a_rerun_resumes_from_the_parts_already_done(tmp_path):
    from agents.navigation.reproduce import Config, Parts

    calls = []

    def work():
        calls.append(1)
        (tmp_path / "net.pt").write_bytes(b"x")
        return {"value": np.float64(0.5), "list": (1, 2)}

    cfg = Config(work_dir=str(tmp_path / "work"), demo_frames=10)
    name, fields = "imitation flag, old teacher", ("demo_frames", "grid_sizes")
    first = Parts(cfg, total=1).run(name, work, fields=fields)
    again = Parts(dataclasses.replace(cfg, eval_rounds=7), total=1)  # a setting the part does not depend on
    assert again.run(name, work, fields=fields) == first == {"value": 0.5, "list": [1, 2]}
    assert len(calls) == 1 and name in again.sections
    # a setting it depends on changed, or a file the part must leave missing: the part runs again
    Parts(dataclasses.replace(cfg, demo_frames=11), total=1).run(name, work, fields=fields)
    assert len(calls) == 2
    Parts(cfg, total=1).run(name, work, fields=fields, files=(".pt",))
    assert len(calls) == 3
    with pytest.raises(ValueError, match="demo_teacher must be one of memoryless, oracle"):
        Config(demo_teacher="human")


def test_line_in_picture_sees_the_floor_from_the_renderers_nearest_row():
    from agents.navigation.diagnostics import line_in_picture, nearest_visible_floor

    arena = RoomArena("line")
    arena.reset(np.random.default_rng(0))
    assert nearest_visible_floor(arena) == pytest.approx(float(arena.renderer.floor_depths[-1, 0]))
    assert line_in_picture(arena)  # at the start, looking along the first segment
    arena.heading += math.pi
    assert not line_in_picture(arena)  # facing away from it, standing on it


def test_frames_showing_no_item_are_measured_by_rendering_without_the_items():
    from agents.navigation.diagnostics import item_visibility

    kwargs = {"aim_tolerance_deg": 3.0, "downsample": 2, "rounds": 3, "seed": 2}
    # the memoryless flag teacher turns left whenever the flag is not drawn: one action there
    memoryless = item_visibility("flag", memoryless=True, **kwargs)
    assert memoryless["blank"] > 0.1 and memoryless["blank_actions"][1:] == [sum(memoryless["blank_actions"]), 0]
    assert memoryless["bound"] == 1.0 and memoryless["aim_hidden"] == 0.0
    # the oracle turns the short way towards a flag it cannot see: both turns where the frame shows none
    oracle = item_visibility("flag", memoryless=False, **kwargs)
    left, right = oracle["blank_actions"][1:]
    assert left > 0 and right > 0 and oracle["bound"] < 1.0
    assert oracle["aim_hidden"] == oracle["blank"] and sum(oracle["actions"]) == oracle["frames"]


def test_the_teacher_aims_at_what_it_steers_to():
    arena = RoomArena("disks")
    arena.reset(np.random.default_rng(1))
    teacher = RoomTeacher(arena, memoryless=True)
    for _ in range(40):
        aim = teacher.aim(arena)
        action = teacher.act(None)
        if aim is None:
            assert action == RoomAction.TURN_LEFT
        else:
            assert any(aim is d for d in arena.disks)
        arena.step(action)


def test_a_history_stacks_the_earlier_frames_of_the_same_round():
    frames, actions = collect_demonstrations("flag", 150, seed=4, downsample=2, memoryless=True)
    stacked, same = collect_demonstrations("flag", 150, seed=4, downsample=2, memoryless=True, history=(0, 3))
    assert stacked.shape == (150, 2, 45, 60) and np.array_equal(same, actions)
    assert np.array_equal(stacked[:, 0], frames)
    arena = RoomArena("flag")
    arena.reset(np.random.default_rng([4, 0]))
    first_round = 0
    teacher = RoomTeacher(arena, memoryless=True)
    while not arena.done and first_round < 150:
        arena.step(teacher.act(None))
        first_round += 1
    for i in range(first_round):  # within the first round: 3 frames back, or its first frame
        assert np.array_equal(stacked[i, 1], frames[max(0, i - 3)])
    if first_round < 150:  # the next round starts from its own first frame
        assert np.array_equal(stacked[first_round, 1], frames[first_round])
    with pytest.raises(ValueError, match="history must be frame offsets >= 0 starting with 0"):
        collect_demonstrations("flag", 10, seed=4, history=(3, 0))


def test_a_cnn_with_a_history_plays_what_it_was_trained_on():
    torch.manual_seed(0)
    history = (0, 2)
    policy = CNNPolicy(ThesisCNN(45, 60, channels=2), downsample=2, history=history)
    arena = RoomArena("flag")
    arena.reset(np.random.default_rng([5, 0]))  # evaluate_rooms's round 0 of seed 5
    policy.reset()
    seen, played = [], []
    for _ in range(12):
        seen.append(arena.observation())
        played.append(policy.act(seen[-1]))
        arena.step(played[-1])
    stacks = stack_history(np.stack(seen), history)
    assert policy.act_frames(stacks).tolist() == played
    # evaluated side by side, the policy gets the same stacks and so plays the same round
    given = []

    def decide(frames):
        given.append(frames[0])
        return policy.act_frames(frames)

    evaluate_rooms("flag", decide, rounds=1, seed=5, history=history)
    assert np.array_equal(np.stack(given[:12]), stacks)


def test_why_runs_one_imitation_and_keeps_it(tmp_path, capsys):
    from agents.navigation.why import main

    argv = ["--task", "flag", "--frames", "40", "--held-out-frames", "20", "--epochs", "1", "--eval-rounds", "1"]
    argv += ["--history", "0", "2"]
    main([*argv, "--out", str(tmp_path)])
    (path,) = tmp_path.glob("*.json")
    assert path.name == "flag_lr0.0002_h0-2_f40_e1.json"
    import json

    stored = json.loads(path.read_text())
    assert stored["settings"]["history"] == [0, 2] and len(stored["curve"]["held_out_accuracy"]) == 1
    assert stored["agent"]["rounds"] == 1 and sum(stored["class_balance"]) == 40
    main([*argv, "--out", str(tmp_path)])  # the same settings again: kept, not rerun
    assert "exists with these settings" in capsys.readouterr().out
