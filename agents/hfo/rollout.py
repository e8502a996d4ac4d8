"""Batched lockstep rollouts: many HFO trials at once, one network call per cycle for all of them.

``play`` runs trials ``first_trial .. first_trial + trials - 1`` of a config on ``slots`` fields
side by side, each slot a ``sim.trial.TrialLoop``, so every trial follows the one trial rule (its
seed, the seats' resets, a raising policy playing NOOP counted as invalid). A policy that decides in
batches (``batched = True``, the learned policies) is called once per cycle with ``act_batch`` over
every slot (a slot whose trial ended gets the next trial, with its ``starts`` flag set); any other
policy is copied per slot and called with ``act`` as ``sim.hfo.run_trials`` does. A trial's record
depends only on the config, its index and the policies (the same as ``run_trials``'s, and as
``run_trials(config, ..., trials=1, first_trial=i)``) whatever the slot count;
tests/test_sim_trial.py checks it.

Recording (demonstrations, DAgger): ``record_seat`` stores that seat's observations and actions per
trial. With a ``labeler`` (a teacher) the stored action is the labeler's on every state, and the
action played is the labeler's with probability ``beta`` each cycle, else the seat's policy's:
DAgger's mixture policy. The mixing draws come from a generator seeded by the trial's seed.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from sim.actions import NOOP
from sim.hfo import HFOConfig, HFOGame, Outcome, TrialRecord
from sim.highlevel import low_level_of
from sim.params import ServerParams
from sim.policy import Policy
from sim.trial import TrialLoop


@dataclass
class RecordedTrial:
    trial: int
    seed: int
    observations: np.ndarray
    actions: np.ndarray
    outcome: int


@dataclass
class RolloutResult:
    records: list[TrialRecord]
    recorded: list[RecordedTrial] = field(default_factory=list)

    def extend(self, other: RolloutResult) -> None:
        self.records += other.records
        self.recorded += other.recorded

    def sort(self) -> None:
        self.records.sort(key=lambda record: record.trial)
        self.recorded.sort(key=lambda trial: trial.trial)


def _is_batched(policy: Policy) -> bool:
    return bool(getattr(policy, "batched", False))


def play(
    config: HFOConfig,
    policies: Sequence[Policy],
    *,
    trials: int | None = None,
    first_trial: int = 0,
    slots: int = 256,
    params: ServerParams | None = None,
    record_seat: int | None = None,
    labeler: Policy | None = None,
    beta: float = 1.0,
    max_samples: int | None = None,
    on_trial: Callable[[TrialRecord], None] | None = None,
) -> RolloutResult:
    """Play exactly ``trials`` trials (default ``config.trials``) in lockstep; see the module doc.
    With ``max_samples`` no trial starts once that many recorded steps are reached (the caller
    trims the overshoot)."""
    if len(policies) != config.num_players:
        raise ValueError(f"{config.offense}v{config.defense} needs {config.num_players} policies, got {len(policies)}")
    if labeler is not None and record_seat is None:
        raise ValueError("a labeler needs a record_seat")
    total = config.trials if trials is None else trials
    slots = max(1, min(slots, total)) if total else 0
    loops = [TrialLoop(HFOGame(config, params)) for _ in range(slots)]
    specs = config.seat_specs()
    batched = [_is_batched(policy) for policy in policies]
    for policy, spec, is_batched in zip(policies, specs, batched, strict=True):
        if is_batched:
            policy.reset(spec, seed=None)  # checks the observation size once
    # per-slot copies of the policies that act one trial at a time (they may keep per-trial state)
    local = [
        [copy.deepcopy(policy) if not b else None for policy, b in zip(policies, batched, strict=True)]
        for _ in range(slots)
    ]
    labelers = [low_level_of(copy.deepcopy(labeler)) for _ in range(slots)] if labeler is not None else []
    result = RolloutResult(records=[])
    next_trial, last_trial = first_trial, first_trial + total
    current: list[int | None] = [None] * slots
    starts = np.zeros(slots, dtype=bool)
    mixers: list[np.random.Generator | None] = [None] * slots
    buffers: list[tuple[list, list] | None] = [None] * slots
    recorded_steps = 0

    def start(slot: int) -> bool:
        nonlocal next_trial
        if next_trial >= last_trial or (max_samples is not None and recorded_steps >= max_samples):
            current[slot] = None
            return False
        loop = loops[slot]
        current[slot] = next_trial
        seed, _ = loop.begin(next_trial)
        next_trial += 1
        for index, policy in enumerate(local[slot]):
            if policy is not None:
                loop.reset_policy(policy, index)
        if labeler is not None:
            loop.reset_policy(labelers[slot], record_seat)
            mixers[slot] = np.random.default_rng([seed, 0xDA66E])
        if record_seat is not None:
            buffers[slot] = ([], [])
        starts[slot] = True
        return True

    for slot in range(slots):
        start(slot)
    size = {index: spec.observation_size for index, spec in enumerate(specs)}
    while any(trial is not None for trial in current):
        active = [slot for slot in range(slots) if current[slot] is not None]
        chosen: list[list] = [[None] * config.num_players for _ in range(slots)]
        for index, policy in enumerate(policies):
            if batched[index]:
                # every slot gets a row (a finished slot a zero row) so rows keep their hidden state
                batch = np.zeros((slots, size[index]), dtype=np.float32)
                for slot in active:
                    batch[slot] = loops[slot].observations[index]
                rows = np.asarray(policy.act_batch(batch, starts), dtype=np.float64)
                for slot in active:
                    chosen[slot][index] = rows[slot]
            else:
                for slot in active:
                    loop = loops[slot]
                    chosen[slot][index] = loop.act(local[slot][index], loop.observations[index])
        starts[:] = False
        for slot in active:
            loop, actions = loops[slot], chosen[slot]
            if labeler is not None:
                observation = loop.observations[record_seat]
                label = loop.act(labelers[slot], observation)
                if beta >= 1.0 or mixers[slot].random() < beta:
                    actions[record_seat] = label
                buffers[slot][0].append(observation)
                # the label as the labeler gave it (a raising labeler's: NOOP, as played)
                buffers[slot][1].append(np.asarray(NOOP if isinstance(label, Exception) else label, np.float64))
                recorded_steps += 1
            elif record_seat is not None:
                buffers[slot][0].append(loop.observations[record_seat])
            step = loop.step(actions)
            if record_seat is not None and labeler is None:
                buffers[slot][1].append(loop.game.last_actions[record_seat].copy())  # the action played
                recorded_steps += 1
            if step.status != Outcome.IN_GAME:
                record = loop.finish()
                result.records.append(record)
                if record_seat is not None:
                    obs, acts = buffers[slot]
                    result.recorded.append(
                        RecordedTrial(
                            current[slot],
                            loop.seed,
                            np.asarray(obs, np.float32),
                            np.asarray(acts, np.float64),
                            int(step.status),
                        )
                    )
                if on_trial is not None:
                    on_trial(record)
                start(slot)
    result.sort()
    return result


def collect(
    config: HFOConfig,
    policies: Sequence[Policy],
    samples: int,
    *,
    seat: int = 0,
    labeler: Policy | None = None,
    beta: float = 1.0,
    slots: int = 64,
    params: ServerParams | None = None,
    meta: dict | None = None,
    on_trial: Callable[[TrialRecord], None] | None = None,
):
    """Exactly ``samples`` recorded steps of ``seat`` as ``Demonstrations``: whole trials in trial
    order, the last one cut at the budget (its outcome is stored as 0, IN_GAME)."""
    from dataclasses import asdict

    from agents.hfo.checkpoint import versions
    from agents.hfo.data import Demonstrations

    if samples < 1:
        raise ValueError(f"samples must be >= 1, got {samples}")
    # enough trials that the budget, not the trial count, ends the run
    result = play(
        config,
        policies,
        trials=10**9,
        slots=slots,
        params=params,
        record_seat=seat,
        labeler=labeler,
        beta=beta,
        max_samples=samples,
        on_trial=on_trial,
    )
    kept, total = [], 0
    for trial in result.recorded:
        if total >= samples:
            break
        take = min(len(trial.observations), samples - total)
        outcome = trial.outcome if take == len(trial.observations) else int(Outcome.IN_GAME)
        kept.append((trial, take, outcome))
        total += take
    spec = config.seat_specs()[seat]
    recorder = labeler if labeler is not None else policies[seat]
    info = {
        "policy": getattr(recorder, "name", type(recorder).__name__),
        "played_by": getattr(policies[seat], "name", type(policies[seat]).__name__),
        "beta": beta if labeler is not None else 1.0,
        "seat": seat,
        "hfo": asdict(config),
        "seed": config.seed,
        "features": {
            "set": config.features,
            "size": spec.observation_size,
            "team": spec.team,
            "teammates": spec.teammates,
            "opponents": spec.opponents,
        },
        "versions": versions(),
        **(meta or {}),
    }
    lengths = [take for _, take, _ in kept]
    return Demonstrations(
        observations=np.concatenate([t.observations[:take] for t, take, _ in kept]),
        actions=np.concatenate([t.actions[:take] for t, take, _ in kept]),
        offsets=np.concatenate([[0], np.cumsum(lengths)]),
        outcomes=np.array([outcome for _, _, outcome in kept]),
        seeds=np.array([t.seed for t, _, _ in kept], dtype=np.uint64),
        meta=info,
    )
