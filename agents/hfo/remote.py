"""Recording a seat of a server session: any policy joins as a network agent (agents.client) and
what it sees and does is stored as demonstrations, trial by trial, in the same format as an
in-process recording."""

from __future__ import annotations

import numpy as np

from agents.hfo.checkpoint import versions
from agents.hfo.data import Demonstrations
from sim.actions import sanitize
from sim.hfo import Outcome
from sim.policy import Policy


class Recorder(Policy):
    """Wraps a policy; keeps every (observation, action) it is asked for, per trial."""

    def __init__(self, policy: Policy):
        self.policy = policy
        self.name = getattr(policy, "name", "policy")
        self.trials: list[tuple[int, list, list]] = []

    def reset(self, spec=None, seed=None):
        self.spec = spec
        self.policy.reset(spec, seed=seed)
        self.trials.append((int(seed or 0), [], []))

    def act(self, observation):
        action = self.policy.act(observation)
        seed, observations, actions = self.trials[-1]
        observations.append(np.asarray(observation, dtype=np.float32))
        actions.append(np.asarray(sanitize(action)[0], dtype=np.float64))
        return action

    @property
    def total(self) -> int:
        return sum(len(observations) for _, observations, _ in self.trials)


def record_seat(
    policy: Policy,
    samples: int,
    *,
    connect,
    server: str = "touchline",
    match: str = "match",
    team: str = "offense",
    timeout: float | None = 30.0,
) -> Demonstrations:
    """Join a running session, play until it ends (or ``timeout`` seconds without a message) and
    return the first ``samples`` recorded steps; fewer recorded steps raise ``ValueError``."""
    from agents.client import Client

    recorder = Recorder(policy)
    with Client(connect=list(connect), server=server, match=match, team=team, name=f"record-{recorder.name}") as client:
        seat = client.join()
        results = client.play(recorder, timeout=timeout)
    kept, total = [], 0
    for index, (seed, observations, actions) in enumerate(recorder.trials):
        if total >= samples or not observations:
            continue
        take = min(len(observations), samples - total)
        status = results[index]["status"] if index < len(results) else "IN_GAME"
        outcome = int(Outcome[status]) if take == len(observations) and status in Outcome.__members__ else 0
        kept.append((seed, np.stack(observations[:take]), np.stack(actions[:take]), outcome))
        total += take
    if total < samples:
        raise ValueError(
            f"the session ended after {total} recorded samples, {samples} were asked for "
            "(start the server with more trials)"
        )
    spec = seat.spec
    return Demonstrations(
        observations=np.concatenate([k[1] for k in kept]),
        actions=np.concatenate([k[2] for k in kept]),
        offsets=np.concatenate([[0], np.cumsum([len(k[1]) for k in kept])]),
        outcomes=[k[3] for k in kept],
        seeds=np.array([k[0] for k in kept], dtype=np.uint64),
        meta={
            "policy": recorder.name,
            "seat": seat.index,
            "source": {"connect": list(connect), "server": server, "match": match},
            "features": {
                "set": spec.features,
                "size": spec.observation_size,
                "team": spec.team,
                "teammates": spec.teammates,
                "opponents": spec.opponents,
            },
            "versions": versions(),
        },
    )
