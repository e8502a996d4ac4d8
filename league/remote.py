"""Remote participants: a pairing with a network agent is served by ``sim.server.MatchServer``.

The match's keys are ``touchline/<server>/<agent name>/...`` (``[remote] server`` in the tournament
file, the participant's remote name as the match), so an agent joins with
``touchline play --server SERVER --match NAME --connect ENDPOINT``; it plays one pairing per join
and joins again for its next pairing. An agent that does not join within its ``join_timeout`` is a
TIMEOUT and the pairing is skipped; cycles it misses are recorded as TIMEOUT statuses per trial and
an agent that leaves mid-match as ERROR (the server plays NOOP for it from then on).
"""

from __future__ import annotations

from league.participants import AgentFailure, build_policy, is_remote
from sim.hfo import HFOConfig
from sim.matchlog import Recorder, TrialLog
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


def play_remote_trials(config: HFOConfig, params: ServerParams, unit: dict) -> tuple[list[TrialLog], list[dict]]:
    """Serve the unit's trials with the remote seats open; returns the logs and 'left' events.

    The session's trial loop carries the same match-log recorder as ``sim.matchlog.play_trials``,
    so a served trial's log (digest, arrays, events, per-seat invalid actions) is made as a local
    one's; the server adds the cycles each seat missed its deadline (``late``)."""
    from sim.server import MatchServer, ServeOptions
    from sim.server.hfo_session import HFOSession

    seats = unit["seats"]
    remote = [i for i, seat in enumerate(seats) if is_remote(seat)]
    names = {seats[i]["source"] for i in remote}
    if len(names) != 1:
        raise AgentFailure(seats[remote[0]]["name"], "ERROR", "a pairing may hold one remote agent (in any seats)")
    agent = seats[remote[0]]
    policies = [None if is_remote(seat) else build_policy(seat) for seat in seats]
    settings = unit.get("remote") or {}
    options = ServeOptions(
        server=settings.get("server", "touchline"),
        match=agent["source"],
        listen=tuple(settings.get("listen", ("tcp/127.0.0.1:7450",))),
        deadline_ms=1000.0 * agent.get("action_timeout", 1.0),
    )
    recorder = Recorder(keep_arrays=unit["log_path"] is not None)
    session = HFOSession(config, params, observers=[recorder])
    late: dict[int, list[int]] = {}
    left: list[dict] = []

    def sink(record: dict) -> None:
        missed = late.setdefault(record["trial"], [0] * len(seats))
        for index in record["late"]:
            missed[index] += 1

    ended = []

    def on_event(event: dict) -> None:
        if event.get("event") == "match_end":
            ended.append(event)
        elif event.get("event") == "left" and not ended:  # leaving after the end is the normal goodbye
            left.append(event)

    with MatchServer(session, policies, options=options, sink=sink, on_event=on_event, keep_records=False) as server:
        if not server.wait_for_seats(timeout=agent.get("join_timeout", 30.0)):
            raise AgentFailure(
                agent["name"],
                "TIMEOUT",
                f"did not join match {options.match!r} on {', '.join(options.listen)} within "
                f"{agent.get('join_timeout', 30.0):g} s",
            )
        for first, count in _runs(unit["trials"]):
            server.first_trial = first
            server.run(trials=count)
    for log in recorder.logs:
        log.late = late.pop(log.record.trial, [0] * len(seats))
    return recorder.logs, left


__all__ = ["play_remote_trials"]
