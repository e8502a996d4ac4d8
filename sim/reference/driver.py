"""Touchline policies playing in the real HFO: the same ``Policy`` objects, one HFO agent seat each.

``run_trials_in_hfo(config, policies)`` is ``sim.hfo.run_trials`` on the real server: ``policies``
follows Touchline's seat order (offense first, then defense with the goalie first), and a ``None``
seat is played by HFO's own agent2d npc. Each policy is reset at the start of every trial with the
seat's ``SeatSpec`` and acts on HFO's feature vector (``getState()``) each cycle; its action goes to
HFO's ``act`` one to one (``sim.reference.seat.hfo_action``); a ``sim.highlevel.HighLevelPolicy``'s
``decide`` goes to HFO as HFO's own high-level action (MOVE, SHOOT, PASS with HFO's uniform number of
the teammate, ...), which HFO's agent2d behaviours play (``keep_actions`` then keeps ``(HFO action
number, its parameter, 0)``). Trial outcomes and lengths come from
the server's own trial log (the ``.hfo`` file rcssserver's ``HFORef::logEpisode`` writes).

HFO's numbering: offense players get uniform numbers in agent2d's order 11, 7, 8, 9, 10, 6, 3, 2, 4,
5 and the defense 1 (the goalie), 2, 3, ...; HFO's trainer gives the agent seats the lowest of these
(sorted) on offense, and on defense the first ones with ``--agent-play-goalie`` or else the last ones
(``Trainer.run`` in HFO ``bin/Trainer.py``). Touchline's ``SeatSpec.unum`` stays Touchline's (1..n per
team, the goalie 1); ``HFORun.seats`` has both numbers.

After the first trial, HFO's API spends the first cycles of every trial on NOOPs of its own (its
``step`` answers the end of a trial with three more steps, see ``HFOEnvironment::step`` in HFO
``src/HFO.cpp``): a policy's first action of trial k > 0 is executed at the trial's third cycle.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sim.actions import sanitize
from sim.features import DEFENSE_ORDER, OFFENSE_ORDER
from sim.hfo import HFOConfig, Outcome, TrialRecord, trial_seed
from sim.highlevel import HighLevelPolicy, HighLevelType, as_high_level
from sim.params import ConfigError
from sim.policy import Policy, SeatSpec
from sim.reference.launcher import HFOError, HFOOptions, HFOProcess
from sim.reference.seat import IN_GAME, SERVER_DOWN, Seat

RESULTS = {
    "GOAL": Outcome.GOAL,
    "CAPTURED_BY_DEFENSE": Outcome.CAPTURED_BY_DEFENSE,
    "OUT_OF_BOUNDS": Outcome.OUT_OF_BOUNDS,
    "OUT_OF_TIME": Outcome.OUT_OF_TIME,
}


@dataclass(frozen=True)
class SeatPlan:
    """One player of an HFO run: its Touchline seat, its HFO side and uniform number."""

    seat: int  #: Touchline seat index (offense first, then defense, goalie first)
    team: str  #: "offense" (rcssserver's left side) or "defense" (right)
    unum: int  #: HFO's uniform number
    agent: bool  #: a Python agent seat (else HFO's npc)

    @property
    def side(self) -> str:
        return "l" if self.team == "offense" else "r"


def plan_seats(
    offense_agents: int, offense_npcs: int, defense_agents: int, defense_npcs: int, agent_play_goalie: bool
) -> list[SeatPlan]:
    """Every player in Touchline seat order with HFO's uniform number (the trainer's rule)."""
    offense_unums = OFFENSE_ORDER[: offense_agents + offense_npcs]
    agents = sorted(offense_unums[:offense_agents])
    npcs = sorted(set(offense_unums) - set(agents))
    plans = [SeatPlan(k, "offense", unum, k < offense_agents) for k, unum in enumerate(agents + npcs)]
    defense_unums = sorted(DEFENSE_ORDER[: defense_agents + defense_npcs])
    if defense_agents:
        defense_agent_unums = (
            defense_unums[:defense_agents]
            if agent_play_goalie
            else defense_unums[len(defense_unums) - defense_agents :]
        )
    else:
        defense_agent_unums = []
    base = len(plans)
    plans += [SeatPlan(base + k, "defense", unum, unum in defense_agent_unums) for k, unum in enumerate(defense_unums)]
    return plans


@dataclass(frozen=True)
class Episode:
    """One line of the server's ``.hfo`` trial log."""

    number: int
    start: int  #: server cycle the trial was placed at
    end: int  #: server cycle its outcome was decided at
    duration: int
    result: str  #: as logged, e.g. ``GOAL-11``, ``CAPTURED_BY_DEFENSE-1``, ``OUT_OF_TIME``

    @property
    def outcome(self) -> Outcome:
        return RESULTS[self.result.split("-")[0]]

    @property
    def holder(self) -> int | None:
        """The uniform number HFO names with a goal or a capture (its last holder of the ball)."""
        _, _, unum = self.result.partition("-")
        return int(unum) if unum.lstrip("-").isdigit() else None


def read_trial_log(path: str | os.PathLike) -> list[Episode]:
    """The trials of an ``.hfo`` file (``#`` lines are its header)."""
    episodes = []
    for line in Path(path).read_text().splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        number, start, end, duration, result = line.split("\t")
        episodes.append(Episode(int(number), int(start), int(end), int(duration), result.strip()))
    return episodes


@dataclass
class AgentSeat:
    """A Python agent seat: the policy, what it is told at each reset, and its HFO feature set."""

    policy: Policy
    spec: SeatSpec
    plan: SeatPlan
    features: str = "low"


@dataclass
class HFORun:
    """What a run in the real HFO gave."""

    records: list[TrialRecord]
    episodes: list[Episode]
    seats: list[SeatPlan]
    options: HFOOptions
    seconds: float  #: wall time from the first cycle to the last outcome
    cycles: int  #: server cycles over that time
    log_dir: Path | None = None
    port: int | None = None  #: rcssserver's player port (the run used it and the next two)
    #: with ``keep_actions``: per trial, the (cycles, agents, 3) actions each agent seat asked for
    actions: list[np.ndarray] = field(default_factory=list)

    @property
    def cycles_per_second(self) -> float:
        return self.cycles / self.seconds if self.seconds > 0 else 0.0


def play(
    options: HFOOptions,
    seats: Sequence[AgentSeat],
    plans: Sequence[SeatPlan],
    *,
    hfo_dir: str | os.PathLike | None = None,
    log_dir: str | os.PathLike | None = None,
    port: int | None = None,
    keep_actions: bool = False,
    until_server_ends: bool = False,
    on_trial: Callable[[TrialRecord], None] | None = None,
    timeout: float = 60.0,
) -> HFORun:
    """Run ``options.trials`` trials of HFO with one process per agent seat (``seats``, in HFO's
    connection order: offense, then defense, each by uniform number). Always stops HFO.

    ``until_server_ends``: a server that stops first (``options.frames`` ran out) ends the run
    instead of failing it; the unfinished trial's actions are kept."""
    if options.trials < 1:
        raise ConfigError(f"a run in the real HFO needs trials >= 1, got {options.trials}")
    if len(seats) != options.agents:
        raise ConfigError(f"HFO options ask for {options.agents} agent seats, {len(seats)} given")
    server = HFOProcess(options, hfo_dir, log_dir=log_dir, port=port)
    handles: list[Seat] = []
    with server:
        try:
            for index, seat in enumerate(seats):
                prompt = server.wait_for_agent_prompt(timeout)
                goalie = "play_goalie=True" in prompt
                if goalie != seat.spec.goalie:
                    raise HFOError(f"HFO asked for {prompt!r} but seat {index} is {seat.spec}")
                team_name = "base_left" if seat.plan.team == "offense" else "base_right"
                record_dir = server.log_dir if options.record else None
                output = server.scratch / f"seat{index}.out"
                handles.append(Seat(server.hfo_dir, server.port, team_name, goalie, seat.features, output, record_dir))
            states = [handle.wait_ready(timeout) for handle in handles]
            for seat, handle in zip(seats, handles, strict=True):
                if handle.unum != seat.plan.unum:
                    raise HFOError(f"HFO gave seat {seat.spec} uniform number {handle.unum}, expected {seat.plan.unum}")
            run = _trial_loop(
                options, seats, handles, states, server, plans, keep_actions, until_server_ends, on_trial, timeout
            )
        finally:
            for handle in handles:
                handle.close()
        server.wait(5.0)  # after its last trial the server finishes and the launcher ends by itself
    run.log_dir = Path(log_dir) if log_dir is not None else None  # else the logs went with the scratch dir
    return run


def _trial_loop(
    options, seats, handles, states, server, plans, keep_actions, until_server_ends, on_trial, timeout
) -> HFORun:
    records: list[TrialRecord] = []
    episodes: list[Episode] = []
    invalid = 0
    actions_log: list[np.ndarray] = []
    current: list[np.ndarray] = []
    started = time.perf_counter()
    trial = 0
    _reset_policies(seats, options.seed, trial)
    while trial < options.trials:
        actions = []
        for seat, state, handle in zip(seats, states, handles, strict=True):
            if isinstance(seat.policy, HighLevelPolicy):
                number, params, reason = _high_level(seat, state, plans)
                handle.send_hfo(number, params)
                invalid += reason is not None
                actions.append((number, params[0] if params else 0.0, 0.0))
                continue
            try:
                raw = seat.policy.act(state)
            except Exception as error:  # a broken policy must not stop the run: NOOP, counted
                raw = error
            action, reason = sanitize(raw)
            invalid += reason is not None
            actions.append(action)
            handle.send(action)
        if keep_actions:
            current.append(np.array(actions, dtype=np.float64).reshape(len(actions), 3))
        results = [handle.receive(timeout) for handle in handles]
        states = [state for _, state in results]
        status = results[0][0]
        if status == SERVER_DOWN and until_server_ends:
            if keep_actions and current:
                actions_log.append(np.stack(current))
            break
        if status == SERVER_DOWN:
            raise HFOError(f"the HFO server went down after {trial} trials:\n" + server.output_tail())
        if status == IN_GAME:
            continue
        episodes = _episodes(server, trial + 1, timeout)
        episode = episodes[trial]
        if episode.outcome != Outcome(status):
            raise HFOError(f"trial {trial}: the agents were told {Outcome(status).name}, the server logged {episode}")
        record = _record(trial, options.seed, episode, plans, invalid)
        records.append(record)
        if keep_actions:
            actions_log.append(np.stack(current))
            current = []
        if on_trial is not None:
            on_trial(record)
        invalid = 0
        trial += 1
        _reset_policies(seats, options.seed, trial)
    seconds = time.perf_counter() - started
    if until_server_ends:
        episodes = _episodes(server, 0, timeout)
    cycles = episodes[-1].end - episodes[0].start if episodes else 0
    return HFORun(records, episodes, list(plans), options, seconds, cycles, server.log_dir, server.port, actions_log)


def _high_level(seat: AgentSeat, state: np.ndarray, plans: Sequence[SeatPlan]):
    """HFO's ``act`` arguments for a ``HighLevelPolicy``'s decision: its HFO action number, and for
    PASS and MARK_PLAYER the HFO uniform number of the Touchline teammate or opponent it names, so
    that HFO's own agent2d behaviours (``Agent::actionImpl``) play it. An unreadable decision (or one
    that raised) plays NOOP and is counted, with the reason."""
    try:
        action = as_high_level(seat.policy.decide(state), seat.spec)
    except Exception as error:  # a broken policy must not stop the run
        return int(HighLevelType.NOOP), (), f"the policy's high-level action: {error}"
    seat.policy.last = action
    if action.type in (HighLevelType.PASS, HighLevelType.MARK_PLAYER):
        team = seat.plan.team if action.type == HighLevelType.PASS else _other(seat.plan.team)
        members = [plan for plan in plans if plan.team == team]
        return int(action.type), (float(members[action.unum - 1].unum),), None
    return int(action.type), (), None


def _other(team: str) -> str:
    return "defense" if team == "offense" else "offense"


def _reset_policies(seats, seed: int, trial: int) -> None:
    base = trial_seed(max(seed, 0), trial)
    for seat in seats:
        seat.policy.reset(seat.spec, seed=base + seat.plan.seat)


def _episodes(server: HFOProcess, count: int, timeout: float) -> list[Episode]:
    """The server's trial log once it has ``count`` lines (it is written as each trial ends)."""
    deadline = time.monotonic() + timeout
    while True:
        logs = sorted(server.log_dir.glob("*.hfo"))
        episodes = read_trial_log(logs[-1]) if logs else []
        if len(episodes) >= count:
            return episodes
        if time.monotonic() > deadline:
            raise HFOError(f"the server's trial log has {len(episodes)} trials, expected {count}")
        time.sleep(0.01)


def _record(trial: int, seed: int, episode: Episode, plans: Sequence[SeatPlan], invalid: int) -> TrialRecord:
    """A Touchline trial record from the server's log line. HFO names the ball's last holder with a
    goal (an offense player) or a capture (a defense player)."""
    holder = None
    team = {Outcome.GOAL: "offense", Outcome.CAPTURED_BY_DEFENSE: "defense"}.get(episode.outcome)
    if team is not None and episode.holder is not None:
        for plan in plans:
            if plan.team == team and plan.unum == episode.holder:
                first = next(p.seat for p in plans if p.team == team)
                holder = (team, plan.seat - first + 1)
    return TrialRecord(
        trial=trial,
        seed=seed,
        outcome=episode.outcome,
        cycles=episode.duration,
        last_touch=holder,
        scorer=holder if episode.outcome == Outcome.GOAL else None,
        invalid_actions=invalid,
    )


# -- Touchline configs ---------------------------------------------------------------------------------
def options_for(config: HFOConfig, policies: Sequence[Policy | None], **changes) -> tuple[HFOOptions, list[SeatPlan]]:
    """HFO's options and seat plan for a Touchline config where ``None`` seats are HFO's npcs.

    Offense agents must come before offense npcs; on defense the agents are either the first seats
    (the goalie among them: ``--agent-play-goalie``) or the last ones, as HFO's trainer seats them."""
    if len(policies) != config.num_players:
        raise ConfigError(f"{config.offense}v{config.defense} needs {config.num_players} seats, got {len(policies)}")
    offense = [p is not None for p in policies[: config.offense]]
    defense = [p is not None for p in policies[config.offense :]]
    offense_agents = sum(offense)
    if offense != [True] * offense_agents + [False] * (config.offense - offense_agents):
        raise ConfigError("HFO seats offense agents before offense npcs: put the policies first, then None")
    defense_agents = sum(defense)
    goalie_agent = bool(defense) and defense[0]
    npcs = config.defense - defense_agents
    expected = [True] * defense_agents + [False] * npcs if goalie_agent else [False] * npcs + [True] * defense_agents
    if defense != expected:
        raise ConfigError(
            "HFO seats defense agents either first (with the goalie: --agent-play-goalie) or last: "
            "give the defense as policies then None, or None then policies"
        )
    if offense_agents + defense_agents == 0:
        raise ConfigError("a run in the real HFO needs at least one policy seat (None seats are HFO's npcs)")
    values = dict(
        offense_agents=offense_agents,
        offense_npcs=config.offense - offense_agents,
        defense_agents=defense_agents,
        defense_npcs=npcs,
        agent_play_goalie=goalie_agent,
        trials=config.trials,
        frames_per_trial=config.frames_per_trial,
        untouched_time=config.untouched_time,
        # Touchline's -1 (a random offense player on the ball) is HFO's "more than the offense"
        offense_on_ball=config.offense + 1 if config.offense_on_ball < 0 else config.offense_on_ball,
        ball_x_min=config.ball_x_min,
        ball_x_max=config.ball_x_max,
        ball_y_min=config.ball_y_min,
        ball_y_max=config.ball_y_max,
        seed=config.seed,
        fullstate=config.fullstate,
        deterministic=config.deterministic,
    )
    values.update(changes)
    options = HFOOptions(**values)
    plans = plan_seats(offense_agents, options.offense_npcs, defense_agents, npcs, goalie_agent)
    return options, plans


def run_trials_in_hfo(
    config: HFOConfig,
    policies: Sequence[Policy | None],
    *,
    hfo_dir: str | os.PathLike | None = None,
    log_dir: str | os.PathLike | None = None,
    logging: bool = False,
    record: bool = False,
    on_trial: Callable[[TrialRecord], None] | None = None,
    timeout: float = 60.0,
) -> HFORun:
    """``config.trials`` trials of ``config`` in the real HFO, ``policies`` in Touchline's seat order
    (``None``: HFO's npc plays the seat). ``logging`` keeps rcssserver's .rcg/.rcl and ``record`` HFO's
    agent logs, both in ``log_dir``."""
    options, plans = options_for(config, policies, logging=logging, record=record)
    specs = config.seat_specs()
    seats = [AgentSeat(policies[plan.seat], specs[plan.seat], plan, config.features) for plan in plans if plan.agent]
    return play(options, seats, plans, hfo_dir=hfo_dir, log_dir=log_dir, on_trial=on_trial, timeout=timeout)
