"""Record HFO's SHOOT kicks with the states they were decided in.

A run in the real HFO with ``--fullstate``: ``teachers.highlevel.ScriptedHighLevel`` (SHOOT within
20 m of the goal, DRIBBLE farther out, MOVE without the ball) plays the offense agent seat through
HFO's high-level actions, so HFO's agent2d code (``Agent::doSmartKick``: ``ShootGenerator`` and
librcsc's ``Body_SmartKick``) plays each SHOOT; Touchline's goalie plays the defense agent seat. The
game log (``sim.reference.rcg``) gives every state and the command log (``sim.reference.rcl``) the
attacker's command in it. A test puts Touchline's world into each state in order, lets
``sim.highlevel.Controller`` play the same decision and compares the kicks
(tests/test_fidelity_highlevel.py). Regenerate the committed file with::

    python -m sim.reference.record_shots --hfo-dir DIR [--trials 80] [--seed 3]

The file keeps the shows in which the ball is within 1.2 m of the attacker (only there can a
course be found or a kick be sent), in order: ``cycles`` (S), ``ball`` (S, 4: x, y, vx, vy),
``players`` (S, 2, 5: x, y, vx, vy, body; the attacker, then the goalie) and ``commands`` (S, 3:
1 for a kick else 0, its power and direction); and ``meta`` (the options and the server's trial
log). docs/FIDELITY.md, "High-level actions".
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np

import teachers
from sim.hfo import HFOConfig
from sim.reference.driver import run_trials_in_hfo
from sim.reference.rcg import parse_rcg
from sim.reference.rcl import parse_rcl
from teachers.highlevel import ScriptedHighLevel

NEAR = 1.2  #: metres from the attacker's centre to the ball within which a show is kept
DEFAULT_OUT = Path(__file__).resolve().parents[2] / "tests" / "golden" / "highlevel" / "shoot_1v1.npz"


def extract(log_dir: Path) -> dict:
    """The arrays of the file from a run's ``.rcg`` and ``.rcl`` in ``log_dir``."""
    log = parse_rcg(next(log_dir.glob("*.rcg")))
    body = parse_rcl(next(log_dir.glob("*.rcl"))).body_commands("base_left", 11)
    attacker, goalie = log.players["l11"], log.players["r1"]
    cycles, ball, players, commands, seen = [], [], [], [], set()
    for row in range(len(log.times)):
        cycle = int(log.times[row])
        if cycle in seen or attacker.state[row] == 0:
            continue  # a stoppage's repeated show, or before the players are on the pitch
        seen.add(cycle)
        if np.hypot(*(log.ball[row, :2] - attacker.position[row])) > NEAR:
            continue
        command = body.get(cycle)
        kick = command is not None and command.name == "kick"
        cycles.append(cycle)
        ball.append(log.ball[row])
        players.append(
            [[*p.position[row], *p.velocity[row], p.body[row]] for p in (attacker, goalie)],
        )
        commands.append((1.0, *command.numbers()[:2]) if kick else (0.0, 0.0, 0.0))
    return {
        "cycles": np.array(cycles, dtype=np.int64),
        "ball": np.array(ball, dtype=np.float64),
        "players": np.array(players, dtype=np.float64),
        "commands": np.array(commands, dtype=np.float64),
    }


def record(hfo_dir: str | None, trials: int, seed: int, out: Path) -> dict:
    config = HFOConfig(trials=trials, seed=seed, fullstate=True)
    with tempfile.TemporaryDirectory() as scratch:
        run = run_trials_in_hfo(
            config,
            [ScriptedHighLevel(), teachers.make("goalie")],
            hfo_dir=hfo_dir,
            log_dir=scratch,
            logging=True,
        )
        arrays = extract(Path(scratch))
    meta = {
        "trials": trials,
        "seed": seed,
        "fullstate": True,
        "policies": ["ScriptedHighLevel", "goalie"],
        "episodes": [[e.number, e.start, e.end, e.result] for e in run.episodes],
    }
    out.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out, meta=np.array(json.dumps(meta)), **arrays)
    return arrays


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hfo-dir", help="a built HFO (default: $TOUCHLINE_HFO_DIR)")
    parser.add_argument("--trials", type=int, default=80)
    parser.add_argument("--seed", type=int, default=3)
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--from-logs", type=Path, help="extract from the .rcg/.rcl of a run already in this folder")
    args = parser.parse_args(argv)
    if args.from_logs:
        arrays = extract(args.from_logs)
        np.savez_compressed(args.out, meta=np.array(json.dumps({"from_logs": True})), **arrays)
    else:
        arrays = record(args.hfo_dir, args.trials, args.seed, args.out)
    kicks = int(arrays["commands"][:, 0].sum())
    print(f"{args.out}: {len(arrays['cycles'])} shows near the ball, {kicks} kicks")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
