"""Record the golden traces under ``tests/golden`` from the real HFO.

    python -m sim.reference.record_golden --hfo-dir DIR [--only NAME ...] [--out tests/golden]

Every scenario is one run of HFO with ``--deterministic --fullstate`` (no player, ball or kick noise;
exact features for the scripted seats) and rcssserver's logs on; the ball is placed at one point
(``--ball-x-min = --ball-x-max`` and the same for y) and ``--seed`` fixes where HFO's referee puts the
players (``HFORef::resetField`` in rcssserver ``src/referee.cpp``), so the starts are the same on every
run. Scripted seats (``sim.reference.scripts``) play each trial; the trace of each trial is built from
the game log and the command log (``sim.reference.golden.build_trace``). The placement files come
from runs of HFO's npcs only, trials of two cycles, the placement of each trial read from the game
log. One HFO instance runs at a time.
"""

from __future__ import annotations

import argparse
import gzip
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from sim.actions import NOOP, Dash, Turn
from sim.hfo import HFOConfig
from sim.params import ConfigError
from sim.reference import golden
from sim.reference import scripts as s
from sim.reference.driver import AgentSeat, plan_seats, play, read_trial_log
from sim.reference.launcher import HFOOptions, HFOProcess
from sim.reference.locate import find_hfo
from sim.reference.rcg import parse_rcg
from sim.reference.rcl import parse_rcl

SEED = 7
#: scenarios whose game and command logs are kept too (``raw/``), for the parser tests
RAW_SCENARIOS = ("turn", "catch_ban")
#: the HFO and server this was recorded with (stored in every file)
SOURCE = "HFO b8b2a1d, rcssserver 15.2.2 (mhauskn/rcssserver 82212ee), librcsc d222758"
BALL_NEAR_GOAL = 0.9  #: ball x as a fraction of half the pitch: 47.25 m
POST_Y = 7.07 / 34.0  #: the post's centre line (goal_width / 2 + goal_post_size)


@dataclass
class Scenario:
    name: str
    description: str
    options: HFOOptions
    #: one script per agent seat (offense seats first, then defense)
    scripts: list[s.Script]
    features: str = "high"
    #: the server stops after options.frames: the last trial may have no outcome
    until_server_ends: bool = False
    notes: dict = field(default_factory=dict)


def _physics(**changes) -> HFOOptions:
    """One offense agent alone, the ball at a fixed point, no time limit from an untouched ball."""
    values = dict(
        offense_agents=1,
        defense_npcs=0,
        trials=1,
        untouched_time=-1,
        seed=SEED,
        deterministic=True,
        fullstate=True,
        logging=True,
        ball_x_min=0.1,
        ball_x_max=0.1,
        ball_y_min=0.0,
        ball_y_max=0.0,
    )
    values.update(changes)
    return HFOOptions(**values)


def _on_ball(x: float, y: float = 0.0, **changes) -> HFOOptions:
    return _physics(offense_on_ball=1, ball_x_min=x, ball_x_max=x, ball_y_min=y, ball_y_max=y, **changes)


def _dash_script() -> s.Script:
    steps = []
    for direction in (0, 45, 90, 135, 180, -135, -90, -45, 30, -100, 170):
        steps += [s.Repeat(Dash(100, direction), 4), s.wait(6)]
    for power, direction in ((-100, 0), (-60, 90), (-100, -45), (30, 0), (-30, 180)):
        steps += [s.Repeat(Dash(power, direction), 4), s.wait(6)]
    return s.Script([steps])


def _turn_script() -> s.Script:
    steps = s.actions(Turn(30), Turn(-90), Turn(180), Turn(-180), Turn(45), Turn(0), Turn(-10))
    steps += [s.Repeat(Dash(100, 0), 3), *s.actions(Turn(30), Turn(30), Turn(30))]
    steps += [s.Repeat(Dash(100, 0), 2), *s.actions(Turn(-60), NOOP, NOOP, Turn(90))]
    steps += [s.Repeat(Dash(100, 0), 5), *s.actions(Turn(180), Turn(-45), Turn(10))]
    steps += [s.Repeat(Dash(50, 90), 3), *s.actions(Turn(20), Turn(-150)), s.wait(5)]
    return s.Script([steps])


def _stamina_script() -> s.Script:
    steps = []
    for _ in range(14):
        steps += [s.Repeat(Dash(60, 0), 15), s.Repeat(Dash(100, 180), 15)]
    for _ in range(4):
        steps += [s.Repeat(Dash(-100, 0), 10), s.Repeat(Dash(100, 0), 10)]
    steps.append(s.wait(30))
    return s.Script([steps])


def _kick_script() -> s.Script:
    centre = (26.0, 0.0)
    steps = [s.wait(1), s.KickTo((30.0, 2.0), 30), s.WaitBall(), s.Approach()]
    steps += [s.FaceBall(60), s.KickTo((20.0, 4.0), 25), s.WaitBall(), s.Approach(gap=0.1)]
    steps += [s.FaceBall(-120), s.KickTo((22.0, -4.0), 40), s.WaitBall(), s.Approach(power=60)]
    steps += [s.FaceBall(180), s.KickTo(centre, 100), s.WaitBall(), s.Approach()]
    steps += [s.KickTo((24.0, 3.0), 20), s.KickTo((24.0, 3.0), 20), s.WaitBall(), s.Approach(gap=0.05)]
    steps += [s.FaceBall(90), s.KickTo(centre, 60), s.WaitBall(), s.Approach()]
    steps += [s.KickTo(centre, 5), s.wait(5)]
    return s.Script([steps])


def _tackle_script() -> s.Script:
    near = [s.wait(1), s.FaceBall(0), s.Approach(power=40, gap=0.1), s.FaceBall(0)]
    return s.Script(
        [
            near + [s.tackle(0), s.Repeat(Dash(100, 0), 12)],
            near + [s.tackle(90), s.Repeat(Dash(100, 0), 12)],
            [s.wait(1), s.FaceBall(0), s.Repeat(Dash(-100, 0), 4), s.wait(3), s.tackle(0), s.Repeat(Dash(100, 0), 14)],
        ]
    )


def _collide_ball_script() -> s.Script:
    return s.Script(
        [
            [s.wait(2), s.FaceBall(0), s.Repeat(Dash(100, 0), 15), s.wait(4), s.FaceBall(0), s.Repeat(Dash(50, 0), 8)],
            [s.wait(4), s.FaceBall(30), s.Repeat(Dash(100, 0), 6), s.wait(4)],
        ]
    )


def _teammate(view: s.View):
    return view.teammates[0]


def _collide_players_scripts() -> list[s.Script]:
    chase = [s.Towards(_teammate, 40), s.Repeat(Dash(100, 0), 6), s.wait(6)]
    return [s.Script([chase]), s.Script([chase + [s.Face((26.0, 0.0)), s.Repeat(Dash(100, 180), 6)]])]


def _post_script() -> s.Script:
    post = 7.07
    return s.Script(
        [
            [s.wait(1), s.KickTo((52.44, post), 40)],
            [s.wait(1), s.KickTo((52.44, post - 0.1), 40)],
            [s.wait(1), s.KickTo((52.44, post + 0.1), 40)],
        ]
    )


def _ball_within(distance: float):
    return lambda view: view.distance_to(view.ball) < distance


def _catch_scripts(always: bool) -> list[s.Script]:
    offense = s.Script([[s.wait(1), s.KickTo((52.5, 0.0), 15)]])
    condition = (lambda view: True) if always else _ball_within(1.25)
    goalie = s.Script([[s.CatchWhen(condition, 60)]])
    return [offense, goalie]


def _shots_script() -> s.Script:
    return s.Script(
        [
            [s.wait(1), s.KickTo((52.5, 0.0), 100)],
            [s.wait(1), s.KickTo((52.5, 6.9), 70)],
            [s.wait(1), s.KickTo((52.5, 7.3), 70)],
            [s.wait(1), s.KickTo((42.0, 40.0), 100)],
        ]
    )


def _dribbler() -> s.Script:
    """Dribble at the goal with small kicks until something ends the trial."""
    goal = (52.5, 0.0)
    steps = []
    for _ in range(12):
        steps += [s.Approach(), s.KickTo(goal, 25), s.wait(1)]
    return s.Script([steps] * 5)


def scenarios() -> list[Scenario]:
    catch_options = dict(defense_agents=1, agent_play_goalie=True, frames=150)
    return [
        Scenario(
            "dash",
            "dash at power 100 in the eight 45-degree directions and four others (rounded by librcsc), at "
            "negative and low power; 4 dashes then 6 cycles of drift each",
            _physics(frames_per_trial=165),
            [_dash_script()],
        ),
        Scenario(
            "turn",
            "HFO TURN at rest and while moving (librcsc sends angle * (1 + inertia_moment * speed), clipped to 180)",
            _physics(frames_per_trial=50),
            [_turn_script()],
        ),
        Scenario(
            "stamina",
            "530 cycles of running: dash 60 forward and 100 backward-facing, then dash -100 and 100; stamina, "
            "effort and recovery fall, extra stamina is used, then recovery",
            _physics(frames_per_trial=540),
            [_stamina_script()],
        ),
        Scenario(
            "kick",
            "kicks at several powers, ball angles and distances (after turns, near and far approaches, a "
            "kick on a moving ball); the chases between them",
            _on_ball(0.4, frames_per_trial=500),
            [_kick_script()],
        ),
        Scenario(
            "tackle",
            "a tackle with the ball just ahead (succeeds), one at 90 degrees, one with the ball out of "
            "reach (fails); the freeze after each",
            _on_ball(0.5, trials=3, frames_per_trial=40),
            [_tackle_script()],
        ),
        Scenario(
            "collide_ball",
            "a player dashing into the ball without kicking it; the overlap HFO's placement makes with "
            "--offense-on-ball (trial 2 starts with it)",
            _on_ball(0.5, trials=2, frames_per_trial=40),
            [_collide_ball_script()],
        ),
        Scenario(
            "collide_players",
            "two offense players running into each other, then pushing",
            _physics(offense_agents=2, ball_x_min=0.5, ball_x_max=0.5, frames_per_trial=70),
            _collide_players_scripts(),
        ),
        Scenario(
            "post",
            "kicks at the goal post: at its centre, just inside, just outside",
            _on_ball(BALL_NEAR_GOAL, POST_Y, trials=3, frames_per_trial=40),
            [_post_script()],
        ),
        Scenario(
            "catch_ban",
            "a soft shot at the goalie agent, who sends CATCH every cycle from the start: out-of-reach "
            "attempts, the 5-cycle catch ban after each, then the catch",
            _on_ball(BALL_NEAR_GOAL, **catch_options),
            _catch_scripts(always=True),
            until_server_ends=True,
        ),
        Scenario(
            "catch",
            "a soft shot at the goalie agent, who catches once the ball is within 1.25 m",
            _on_ball(BALL_NEAR_GOAL, **catch_options),
            _catch_scripts(always=False),
            until_server_ends=True,
        ),
        Scenario(
            "outcome_shots",
            "outcomes of shots from 42 m: a goal, a goal just inside the post, out of bounds just outside "
            "it, out of bounds over the side line",
            _on_ball(0.8, trials=4, frames_per_trial=100, untouched_time=100),
            [_shots_script()],
        ),
        Scenario(
            "outcome_time",
            "OUT_OF_TIME twice: the ball left untouched for more than 100 cycles, then a player holding the "
            "ball until the trial's 150 frames run out",
            _physics(trials=2, frames_per_trial=150, untouched_time=100),
            [s.Script([[s.wait(300)], [s.Approach(), s.wait(300)]])],
        ),
        Scenario(
            "outcome_goalie",
            "a scripted dribbler against HFO's agent2d goalie npc, five trials from HFO's default placement",
            _physics(
                trials=5,
                defense_npcs=1,
                untouched_time=100,
                ball_x_min=0.0,
                ball_x_max=0.2,
                ball_y_min=-0.8,
                ball_y_max=0.8,
            ),
            [_dribbler()],
        ),
    ]


def _players(plans, specs, options: HFOOptions) -> list[dict]:
    agent_index = {}
    for plan in plans:
        if plan.agent:
            agent_index[plan.seat] = len(agent_index)
    return [
        {
            "name": f"{plan.side}{plan.unum}",
            "team": plan.team,
            "unum": plan.unum,
            "touchline_unum": specs[plan.seat].unum,
            "goalie": specs[plan.seat].goalie,
            "agent": plan.agent,
            "agent_index": agent_index.get(plan.seat),
        }
        for plan in plans
    ]


def record_scenario(scenario: Scenario, hfo_dir: Path, out: Path, raw: Path | None = None) -> list[Path]:
    """Record one scenario's traces into ``out``; with ``raw``, also its game and command logs (gzip),
    the command log without the trainer's and the parked npcs' set-up chatter before kick-off."""
    options = scenario.options
    plans = plan_seats(
        options.offense_agents,
        options.offense_npcs,
        options.defense_agents,
        options.defense_npcs,
        options.agent_play_goalie,
    )
    config = HFOConfig(
        offense=options.offense_agents + options.offense_npcs,
        defense=options.defense_agents + options.defense_npcs,
        features=scenario.features,
    )
    specs = config.seat_specs()
    agents = [plan for plan in plans if plan.agent]
    if len(agents) != len(scenario.scripts):
        raise ConfigError(f"{scenario.name}: {len(agents)} agent seats, {len(scenario.scripts)} scripts")
    seats = [
        AgentSeat(script, specs[plan.seat], plan, scenario.features)
        for script, plan in zip(scenario.scripts, agents, strict=True)
    ]
    with tempfile.TemporaryDirectory(prefix="touchline-golden-") as logs:
        run = play(
            options,
            seats,
            plans,
            hfo_dir=hfo_dir,
            log_dir=logs,
            keep_actions=True,
            until_server_ends=scenario.until_server_ends,
        )
        game_path, command_path = next(Path(logs).glob("*.rcg")), next(Path(logs).glob("*.rcl"))
        game, commands = parse_rcg(game_path), parse_rcl(command_path)
        if raw is not None:
            _save_raw(game_path, command_path, raw / scenario.name)
    players = _players(plans, specs, options)
    written = []
    trials = max(len(run.actions), len(run.episodes))
    for trial in range(trials):
        episode = run.episodes[trial] if trial < len(run.episodes) else None
        start = episode.start if episode else (run.episodes[-1].end + 1 if run.episodes else 0)
        first = max(start, int(game.times[0]))
        last = episode.end if episode else int(game.times[-1])
        # HFO's API NOOPs the first two cycles of later trials; trial 1's first cycle depends on timing
        first_request = None if trial == 0 else start + 2
        name = scenario.name if trials == 1 else f"{scenario.name}_{trial + 1}"
        trace = golden.build_trace(
            name,
            scenario.description,
            game,
            commands,
            players,
            first,
            last,
            requested=run.actions[trial] if trial < len(run.actions) else None,
            first_request=first_request,
            extra={
                "trial": trial + 1,
                "episode": None if episode is None else vars(episode),
                "hfo_options": options.as_dict(),
                "hfo_arguments": options.arguments(6000, Path("log")),
                "source": SOURCE,
            },
        )
        written.append(golden.save(trace, out / f"{name}.npz"))
    return written


def _save_raw(game_path: Path, command_path: Path, stem: Path) -> None:
    stem.parent.mkdir(parents=True, exist_ok=True)
    with gzip.open(stem.with_suffix(".rcg.gz"), "wt") as handle:
        handle.write(game_path.read_text())
    kept = [line for line in command_path.read_text().splitlines() if not line.startswith("0,")]
    with gzip.open(stem.with_suffix(".rcl.gz"), "wt") as handle:
        handle.write("\n".join(kept) + "\n")


# -- placements ---------------------------------------------------------------------------------------
PLACEMENTS = {"1v1": (1, 1), "2v2": (2, 2), "4v3": (4, 3)}


def record_placements(label: str, trials: int, hfo_dir: Path, out: Path, timeout: float = 900.0) -> Path:
    """``trials`` placements of HFO's default ball range with npcs only: trials of two cycles
    (``--frames-per-trial 1``); trial 1 is skipped (it starts before the first show of the log)."""
    offense, defense = PLACEMENTS[label]
    options = HFOOptions(
        offense_agents=0,
        offense_npcs=offense,
        defense_npcs=defense,
        trials=trials + 1,
        frames_per_trial=1,
        untouched_time=-1,
        seed=SEED,
        logging=True,
    )
    plans = plan_seats(0, offense, 0, defense, False)
    specs = HFOConfig(offense=offense, defense=defense).seat_specs()
    with tempfile.TemporaryDirectory(prefix="touchline-golden-") as logs:
        with HFOProcess(options, hfo_dir, log_dir=logs) as server:
            if not server.wait(timeout):
                raise RuntimeError(
                    f"HFO did not finish {trials + 1} trials in {timeout:.0f} s:\n{server.output_tail()}"
                )
        game = parse_rcg(next(Path(logs).glob("*.rcg")))
        episodes = read_trial_log(next(Path(logs).glob("*.hfo")))
    if len(episodes) < trials + 1:
        raise RuntimeError(f"HFO logged {len(episodes)} trials, expected {trials + 1}")
    starts = [(e.number, e.start) for e in episodes[1 : trials + 1]]
    placements = golden.build_placements(
        f"placements_{label}",
        f"{trials} trial placements of HFO {label} (default ball range, nobody on the ball), seed {SEED}",
        game,
        _players(plans, specs, options),
        starts,
        {"seed": SEED, "hfo_options": options.as_dict(), "source": SOURCE},
    )
    return golden.save(placements, out / f"placements_{label}.npz")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m sim.reference.record_golden", description=__doc__.split("\n")[0])
    parser.add_argument("--hfo-dir", help="a built HFO (default: $TOUCHLINE_HFO_DIR)")
    parser.add_argument("--out", default=str(golden.GOLDEN_DIR), help="where the .npz files go")
    parser.add_argument("--only", action="append", help="record only these scenarios or placements (repeat)")
    parser.add_argument("--placement-trials", type=int, default=1000)
    args = parser.parse_args(argv)
    try:
        hfo_dir = find_hfo(args.hfo_dir)
    except ConfigError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    out = Path(args.out)
    wanted = set(args.only or [])
    known = {scenario.name for scenario in scenarios()} | {f"placements_{label}" for label in PLACEMENTS}
    unknown = wanted - known
    if unknown:
        print(
            f"error: unknown scenario(s) {', '.join(sorted(unknown))}; known: {', '.join(sorted(known))}",
            file=sys.stderr,
        )
        return 2
    for scenario in scenarios():
        if wanted and scenario.name not in wanted:
            continue
        started = time.perf_counter()
        raw = out / "raw" if scenario.name in RAW_SCENARIOS else None
        paths = record_scenario(scenario, hfo_dir, out, raw)
        print(f"{scenario.name}: {', '.join(p.name for p in paths)} ({time.perf_counter() - started:.1f} s)")
    for label in PLACEMENTS:
        if wanted and f"placements_{label}" not in wanted:
            continue
        started = time.perf_counter()
        path = record_placements(label, args.placement_trials, hfo_dir, out)
        print(f"placements_{label}: {path.name} ({time.perf_counter() - started:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
