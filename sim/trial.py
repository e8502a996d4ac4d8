"""The trial loop: the one place where the rule of an HFO trial is written, for every path.

The rule: trial ``i`` of a run seeded ``s`` is placed from ``trial_seed(s, i)``; seat ``k``'s policy
is reset with that seed ``+ k``; each cycle every policy acts on its seat's observation, and a policy
that raises plays NOOP, counted as an invalid action of its seat (``HFOGame.step`` sanitizes every
action and counts, per seat, those it had to change). A ``TrialLoop`` holds one game and applies
the rule; ``play`` runs a whole trial with local policies, and ``begin``/``act``/``step``/``finish``
are the same trial cut into the pieces a caller that gathers actions itself needs (the match server
waiting for network agents, a batched rollout calling one network for many fields).

Observers see every trial a loop plays: ``begin`` after the placement, ``cycle`` after each cycle,
``end`` with the trial's record. ``Trajectory`` keeps every frame; ``sim.matchlog.Recorder`` keeps
what a match log needs; ``CycleRecords`` hands each cycle, as the match server's sink receives it,
to a callable (``league.live.LiveStream`` draws them live).

Who uses the loop: ``sim.hfo.run_trials``, ``sim.matchlog.play_trials`` and ``resimulate``,
``sim.server.hfo_session.HFOSession`` (the match server), ``agents.hfo.rollout.play`` (one loop per
slot, in lockstep), ``sim.hfo_v0`` and ``sim.hfo_gym``. tests/test_sim_trial.py checks that they all
give the same trials.

Seeding is a contract: trial ``i`` draws everything (placement and noise) from its seed alone, so
any trial can be replayed alone and runs split across processes give the same trials.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from sim.actions import Action
from sim.policy import Policy

if TYPE_CHECKING:
    from sim.hfo import HFOGame, StepResult, TrialRecord


def trial_seed(seed: int, trial: int) -> int:
    """The integer seed of one trial, derived from the run's seed."""
    return int(np.random.SeedSequence([seed, trial]).generate_state(1, dtype=np.uint64)[0] >> np.uint64(1))


def safe_act(policy: Policy, observation: np.ndarray) -> Action | Exception:
    """The policy's action, or the exception it raised: ``sanitize`` (in ``HFOGame.step``) turns
    an exception into a NOOP with the reason, counted as an invalid action, and the trial goes on."""
    try:
        return policy.act(observation)
    except Exception as error:  # a broken policy must not stop the match
        return error


class Observer:
    """Sees the trials of a ``TrialLoop``; every hook does nothing by default."""

    def begin(self, loop: TrialLoop) -> None:
        """A trial was placed (``loop.trial``, ``loop.seed``; the game is at cycle 0)."""

    def cycle(self, loop: TrialLoop, result: StepResult) -> None:
        """A cycle was played: ``loop.game`` holds the state after it and the commands executed."""

    def end(self, loop: TrialLoop, record: TrialRecord) -> None:
        """The trial ended with ``record`` (an observer may add to it)."""


class TrialLoop:
    """One field's trials under the trial rule (the module doc), seen by ``observers``."""

    def __init__(self, game: HFOGame, observers: Sequence[Observer] = ()):
        self.game = game
        self.config = game.config
        self.specs = game.specs
        self.observers = list(observers)
        self.trial: int | None = None
        self.seed: int | None = None
        self.observations: list[np.ndarray] = []  #: every seat's observation now (float64)

    def begin(self, trial: int, *, run_seed: int | None = None) -> tuple[int, list[np.ndarray]]:
        """Place trial ``trial`` of the run seeded ``run_seed`` (default the config's seed):
        returns the trial's seed and every seat's first observation."""
        seed = trial_seed(self.config.seed if run_seed is None else run_seed, trial)
        return seed, self.start(trial, seed)

    def start(self, trial: int, seed: int) -> list[np.ndarray]:
        """Place a trial from its seed itself (a replay knows the seed, not the run)."""
        self.trial, self.seed = trial, seed
        self.observations = self.game.reset(seed)
        for observer in self.observers:
            observer.begin(self)
        return self.observations

    def reset_policy(self, policy: Policy, index: int) -> None:
        """Tell seat ``index``'s policy the trial begins: its seat, and the trial's seed + ``index``."""
        policy.reset(self.specs[index], seed=self.seed + index)

    def check_policies(self, policies: Sequence[Policy]) -> None:
        """Refuse a line-up that does not fill every seat exactly."""
        if len(policies) != len(self.specs):
            config = self.config
            raise ValueError(f"{config.offense}v{config.defense} needs {len(self.specs)} policies, got {len(policies)}")

    def reset_policies(self, policies: Sequence[Policy]) -> None:
        self.check_policies(policies)
        for index, policy in enumerate(policies):
            self.reset_policy(policy, index)

    act = staticmethod(safe_act)

    def step(self, actions: Sequence) -> StepResult:
        """Play one cycle with one action per seat, as policies return them (``HFOGame.step``
        sanitizes and counts them)."""
        result = self.game.step(actions)
        self._played(result)
        return result

    def step_commands(self, commands: np.ndarray) -> StepResult:
        """Play one cycle of ``(seats, 3)`` server commands as they are (a re-simulation of
        ``HFOGame.last_commands``: ``step`` turns the policies' HFO actions into them)."""
        result = self.game.step_commands(commands)
        self._played(result)
        return result

    def _played(self, result: StepResult) -> None:
        self.observations = result.observations
        for observer in self.observers:
            observer.cycle(self, result)

    def finish(self) -> TrialRecord:
        """The record of the trial that just ended, after every observer's ``end``."""
        record = self.game.record(self.trial, self.seed)
        for observer in self.observers:
            observer.end(self, record)
        return record

    def play(self, trial: int, policies: Sequence[Policy]) -> TrialRecord:
        """Play trial ``trial`` to its end with one local policy per seat."""
        _, observations = self.begin(trial)
        self.reset_policies(policies)
        while True:
            actions = [safe_act(policy, seen) for policy, seen in zip(policies, observations, strict=True)]
            result = self.step(actions)
            if result.status:  # Outcome.IN_GAME is 0: any other status ends the trial
                return self.finish()
            observations = result.observations


class Trajectory(Observer):
    """Every frame of a trial (``HFOGame.snapshot``: the placement, then the state after each cycle)
    and the commands executed each cycle; at the trial's end, stacked into ``record.trajectory``."""

    def __init__(self):
        self.frames: list[dict] = []
        self.actions: list[np.ndarray] = []

    def begin(self, loop: TrialLoop) -> None:
        self.frames, self.actions = [loop.game.snapshot()], []

    def cycle(self, loop: TrialLoop, result: StepResult) -> None:
        self.frames.append(loop.game.snapshot())
        self.actions.append(loop.game.last_commands.copy())

    def end(self, loop: TrialLoop, record: TrialRecord) -> None:
        record.trajectory = self.arrays()

    def arrays(self) -> dict:
        keys = self.frames[0].keys()
        out = {key: np.stack([frame[key] for frame in self.frames]) for key in keys}
        out["actions"] = np.stack(self.actions) if self.actions else np.zeros((0, 0, 3))
        return out


def cycle_record(game: HFOGame, trial: int, status: str, events: Sequence[str], late: Sequence[int] = ()) -> dict:
    """The record of the cycle just played, as the match server's sink and monitor get it: the
    trial, cycle, status and events, the seats that missed their deadline (``late``), the commands
    executed and the state after the cycle (numpy arrays)."""
    return {
        "trial": trial,
        "cycle": game.cycle,
        "status": status,
        "events": events,
        "late": list(late),
        "actions": game.last_commands.copy(),
        **game.snapshot(),
    }


class CycleRecords(Observer):
    """Hands every cycle's ``cycle_record`` to ``sink`` (``league.live.LiveStream`` draws them)."""

    def __init__(self, sink: Callable[[dict], None]):
        self.sink = sink

    def cycle(self, loop: TrialLoop, result: StepResult) -> None:
        self.sink(cycle_record(loop.game, loop.trial, result.status.name, result.events))


__all__ = ["CycleRecords", "Observer", "Trajectory", "TrialLoop", "cycle_record", "safe_act", "trial_seed"]
