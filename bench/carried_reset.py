"""What a carried run's attacker knows and does around a trial's placement, in Touchline and in HFO.

HFO's trials are one run: a trial starts with the angles and the world model the last one left
(``HFOConfig.carry = "run"``, docs/FIDELITY.md, "A carried run, and MOVE without the ball"). This
plays a high-level policy against the goalie, noise on, and prints per engine:

- ``behind``: trials whose ball lies more than 135 degrees off the attacker's body at the placement;
  of those, how many still have it behind 8 cycles later, the attacker's median turn by then, and
  how many end out of time;
- ``first decision``: where the attacker's low-level vector puts the ball at its first decision of
  the trial (from the second trial on): valid within 3 m of the true ball ("new"), valid further
  off ("stale": mostly where the last trial left it), or invalid.

In HFO the states come from rcssserver's game log and the vectors from HFO's own feature extractor.

    python bench/carried_reset.py [--hfo-dir DIR] [--trials 300] [--seed 2] [--policy random]

Without HFO (no ``--hfo-dir`` and no ``TOUCHLINE_HFO_DIR``) it prints the Touchline rows only.
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

import numpy as np

import teachers
from sim import features as F
from sim.hfo import HFOConfig, HFOGame
from sim.highlevel import View
from sim.reference.locate import HFONotFound, find_hfo
from sim.trial import TrialLoop
from teachers.highlevel import RandomHighLevel, ScriptedHighLevel

POLICIES = {"scripted": ScriptedHighLevel, "random": RandomHighLevel}
BEHIND, LATER, NEAR = 135.0, 8, 3.0


def _angle(a: float) -> float:
    return (a + 180.0) % 360.0 - 180.0


def _ball_off_body(ball, player, body: float) -> float:
    return abs(_angle(math.degrees(math.atan2(ball[1] - player[1], ball[0] - player[0])) - body))


def recording(base):
    """``base`` (a high-level policy class) that keeps its first vector of the trial (``first``)."""

    class Recording(base):
        def reset(self, spec=None, seed=None):
            super().reset(spec, seed)
            self.first = None

        def decide(self, observation):
            if self.first is None:
                self.first = np.array(observation, dtype=np.float64)
            return super().decide(observation)

    return Recording()


def belief(vector: np.ndarray, spec, ball) -> str:
    if vector[F.BALL_POSITION_VALID] <= 0:
        return "invalid"
    believed = View(vector, spec).ball
    return "new" if math.hypot(believed[0] - ball[0], believed[1] - ball[1]) < NEAR else "stale"


def summary(name: str, starts: list[dict]) -> None:
    behind = [s for s in starts if s["off"] > BEHIND]
    still = sum(s["off_later"] > BEHIND for s in behind)
    turns = [s["turn"] for s in behind]
    stuck = sum(s["outcome"] == "OUT_OF_TIME" for s in behind)
    counts = {kind: sum(s["belief"] == kind for s in starts[1:]) for kind in ("new", "stale", "invalid")}
    print(
        f"{name}: {len(starts)} trials; behind at the placement {len(behind)}, still behind {LATER} cycles later "
        f"{still}, median turn {np.median(turns) if turns else float('nan'):.0f} degrees, out of time {stuck}; "
        f"first decision (trials 2..): new {counts['new']}, stale {counts['stale']}, invalid {counts['invalid']}"
    )


def touchline(config: HFOConfig, policy: str) -> list[dict]:
    game = HFOGame(config)
    loop = TrialLoop(game, [])
    attacker = recording(POLICIES[policy])
    policies = [attacker, teachers.make("goalie")]
    starts, state = [], {}
    step, reset = game.step, game.reset

    def traced_reset(seed):
        observations = reset(seed)
        world = game.world
        state.clear()
        state.update(off=_ball_off_body(world.position[0], world.position[1], world.body_angle[0]))
        state["body"] = float(world.body_angle[0])
        return observations

    def traced_step(actions):
        result = step(actions)
        world = game.world
        if game.cycle == LATER:
            state["off_later"] = _ball_off_body(world.position[0], world.position[1], world.body_angle[0])
            state["turn"] = abs(_angle(world.body_angle[0] - state["body"]))
        if game.cycle == config.start_noops:  # the state the first decision's vector shows
            state["ball_at_decision"] = world.position[0].copy()
        return result

    game.reset, game.step = traced_reset, traced_step
    for trial in range(config.trials):
        record = loop.play(trial, policies)
        if "off_later" not in state or "ball_at_decision" not in state:
            continue  # over before the cycles this reads
        vector = attacker.first
        seen = belief(vector, game.specs[0], state["ball_at_decision"]) if vector is not None else "none"
        starts.append({**state, "outcome": record.outcome.name, "belief": seen})
    return starts


def hfo(config: HFOConfig, policy: str, hfo_dir: Path) -> list[dict]:
    from sim.reference.driver import run_trials_in_hfo
    from sim.reference.rcg import parse_rcg

    attacker = recording(POLICIES[policy])
    firsts = []  # each trial's first vector, taken as the trial ends (before the next trial's reset)
    with tempfile.TemporaryDirectory() as scratch:
        run = run_trials_in_hfo(
            config,
            [attacker, teachers.make("goalie")],
            hfo_dir=hfo_dir,
            log_dir=scratch,
            logging=True,
            on_trial=lambda record: firsts.append(attacker.first),
        )
        log = parse_rcg(sorted(Path(scratch).glob("*.rcg"))[-1])
    track = log.players["l11"]  # HFO's 1v1 attacker (uniform numbers of bin/Teams.py)
    spec = config.seat_specs()[0]
    starts = []
    for k, (episode, record) in enumerate(zip(run.episodes, run.records, strict=True)):
        rows = [log.index(c) for c in range(episode.start, episode.end + 1) if (log.times == c).any()]
        if len(rows) <= LATER:
            continue
        # the placement's show, LATER cycles on, and the show the first decision's vector is made from
        first, later, decision = rows[0], rows[LATER], rows[config.start_noops]
        body = track.body[first]
        entry = {
            "off": _ball_off_body(log.ball[first], track.position[first], body),
            "off_later": _ball_off_body(log.ball[later], track.position[later], track.body[later]),
            "turn": abs(_angle(track.body[later] - body)),
            "outcome": record.outcome.name,
            "belief": belief(firsts[k], spec, log.ball[decision]) if firsts[k] is not None else "none",
        }
        starts.append(entry)
    return starts


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hfo-dir", help="a built HFO (default: $TOUCHLINE_HFO_DIR)")
    parser.add_argument("--trials", type=int, default=300)
    parser.add_argument("--seed", type=int, default=2)
    parser.add_argument("--policy", choices=sorted(POLICIES), default="random")
    args = parser.parse_args(argv)
    config = HFOConfig(trials=args.trials, seed=args.seed, carry="run")
    print(f"1v1 {args.policy} high-level policy against the goalie, carry run, noise on, seed {args.seed}")
    summary("touchline", touchline(config, args.policy))
    try:
        hfo_dir = find_hfo(args.hfo_dir)
    except HFONotFound as error:
        print(f"HFO rows skipped: {error}")
        return 0
    summary("hfo", hfo(config, args.policy, hfo_dir))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
