"""Remote participants: a pairing with a network agent is served by ``sim.server.MatchServer``.

The match's keys are ``touchline/<server>/<agent name>/...`` (``[remote] server`` in the tournament
file, the participant's remote name as the match), so an agent joins with
``touchline play --server SERVER --match NAME --connect ENDPOINT``; it plays one pairing per join
and joins again for its next pairing. An agent that does not join within its ``join_timeout`` is a
TIMEOUT and the pairing is skipped; cycles it misses are recorded as TIMEOUT statuses per trial and
an agent that leaves mid-match as ERROR (the server plays NOOP for it from then on).
"""

from __future__ import annotations

import numpy as np

from league.executor import AgentFailure, build_policy
from sim.hfo import HFOConfig
from sim.matchlog import TrialLog, state_arrays, state_digest
from sim.params import ServerParams


def _runs(trials: list[int]) -> list[tuple[int, int]]:
    """Contiguous (first, count) runs of sorted trial numbers."""
    runs: list[tuple[int, int]] = []
    for trial in sorted(trials):
        if runs and runs[-1][0] + runs[-1][1] == trial:
            runs[-1] = (runs[-1][0], runs[-1][1] + 1)
        else:
            runs.append((trial, 1))
    return runs


def _state_rows(trajectory: dict) -> np.ndarray:
    """The float64 rows ``sim.matchlog`` digests, rebuilt from a server trajectory (same layout)."""
    position = np.concatenate((trajectory["ball"][:, None, :], trajectory["players"]), axis=1)
    velocity = np.concatenate((trajectory["ball_velocity"][:, None, :], trajectory["player_velocities"]), axis=1)
    frames = position.shape[0]
    return np.concatenate(
        (position.reshape(frames, -1), velocity.reshape(frames, -1), trajectory["body_angles"], trajectory["stamina"]),
        axis=1,
    )


def play_remote_trials(config: HFOConfig, params: ServerParams, unit: dict) -> tuple[list[TrialLog], list[dict]]:
    """Serve the unit's trials with the remote seats open; returns the logs and 'left' events."""
    from sim.server import MatchServer, ServeOptions

    seats = unit["seats"]
    remote = [i for i, seat in enumerate(seats) if seat["kind"] == "remote"]
    names = {seats[i]["source"] for i in remote}
    if len(names) != 1:
        raise AgentFailure(seats[remote[0]]["name"], "ERROR", "a pairing may hold one remote agent (in any seats)")
    agent = seats[remote[0]]
    policies = [None if seat["kind"] == "remote" else build_policy(seat) for seat in seats]
    settings = unit.get("remote") or {}
    options = ServeOptions(
        server=settings.get("server", "touchline"),
        match=agent["source"],
        listen=tuple(settings.get("listen", ("tcp/127.0.0.1:7450",))),
        deadline_ms=1000.0 * agent.get("action_timeout", 1.0),
    )
    cycles: dict[int, list[dict]] = {}
    left: list[dict] = []

    def sink(record: dict) -> None:
        cycles.setdefault(record["trial"], []).append(
            {"events": record["events"], "late": record["late"], "actions": record["actions"]}
        )

    ended = []

    def on_event(event: dict) -> None:
        if event.get("event") == "match_end":
            ended.append(event)
        elif event.get("event") == "left" and not ended:  # leaving after the end is the normal goodbye
            left.append(event)

    logs: list[TrialLog] = []
    with MatchServer(
        config, policies, params=params, options=options, sink=sink, on_event=on_event, record_trajectories=True
    ) as server:
        if not server.wait_for_seats(timeout=agent.get("join_timeout", 30.0)):
            raise AgentFailure(
                agent["name"],
                "TIMEOUT",
                f"did not join match {options.match!r} on {', '.join(options.listen)} within "
                f"{agent.get('join_timeout', 30.0):g} s",
            )
        for first, count in _runs(unit["trials"]):
            server.first_trial = first
            for record in server.run(trials=count):
                steps = cycles.pop(record.trial, [])
                trajectory = record.trajectory or {}
                actions = np.stack([s["actions"] for s in steps]) if steps else np.zeros((0, len(seats), 3))
                states = _state_rows(trajectory)
                late = [0] * len(seats)
                for step in steps:
                    for index in step["late"]:
                        late[index] += 1
                events = [(k + 1, text) for k, step in enumerate(steps) for text in step["events"]]
                arrays = state_arrays(states, len(seats), actions) if unit["log_path"] else {}
                logs.append(
                    TrialLog(
                        record=record,
                        invalid_actions=[0] * len(seats),
                        events=events,
                        state_digest=state_digest(states),
                        arrays=arrays,
                        late=late,
                    )
                )
    return logs, left


__all__ = ["play_remote_trials"]
