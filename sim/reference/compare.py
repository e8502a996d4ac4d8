"""How far Touchline's engine is from rcssserver on the golden traces.

    python -m sim.reference.compare tests/golden/*.npz [--json] [--tolerance 0.001] [--verbose NAME]

For each trace, Touchline's ``World`` (default ``ServerParams``, deterministic: no noise) is set to
the trace's first state and fed the commands the server executed, and its state is compared with the
server's cycle by cycle:

- ``rollout``: one run from the first state; errors accumulate as they would in a trial;
- ``step``: every cycle from the server's own state of the cycle before, so each error is that one
  cycle's rule alone. The game log does not show a tackle's freeze or the catch ban, so a step right
  after a tackle or a catch may differ for that reason.

Errors are Euclidean, in metres for positions and metres per cycle for velocities, the largest over
the ball and the players; body angles in degrees. The game log rounds to 0.0001, so errors below
about 0.0002 are rounding. Placement files are summarised, not compared (the placement rule is
checked statistically, not cycle by cycle).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from sim.params import ServerParams
from sim.reference import golden
from sim.world import World


def _world(trace: golden.Trace, params: ServerParams) -> World:
    return World(params, len(trace.player_names), trace.goalies)


def _set(world: World, trace: golden.Trace, row: int) -> None:
    world.set_state(
        trace.ball[row, :2],
        trace.ball[row, 2:],
        trace.players[row, :, :2],
        trace.body[row],
        trace.players[row, :, 2:],
    )
    stamina = trace.stamina[row]
    if np.isfinite(stamina[:, :3]).all():
        world.stamina[:] = stamina[:, 0]
        world.effort[:] = stamina[:, 1]
        world.recovery[:] = stamina[:, 2]


def _errors(world: World, trace: golden.Trace, row: int) -> dict[str, tuple[float, str]]:
    """The largest position, velocity, body-angle and stamina errors at ``row`` and which object."""
    names = ["ball", *trace.player_names]
    position = np.vstack([trace.ball[row, :2], trace.players[row, :, :2]])
    velocity = np.vstack([trace.ball[row, 2:], trace.players[row, :, 2:]])
    position_error = np.hypot(*(world.position - position).T)
    velocity_error = np.hypot(*(world.velocity - velocity).T)
    body_error = np.abs((world.body_angle - trace.body[row] + 180.0) % 360.0 - 180.0)
    stamina_error = np.abs(world.stamina - trace.stamina[row, :, 0])
    out = {}
    for key, values, labels in (
        ("position", position_error, names),
        ("velocity", velocity_error, names),
        ("body", body_error, names[1:]),
        ("stamina", stamina_error, names[1:]),
    ):
        if values.size:
            worst = int(np.nanargmax(values))
            out[key] = (float(values[worst]), labels[worst])
        else:
            out[key] = (0.0, "")
    return out


def compare_trace(trace: golden.Trace, params: ServerParams | None = None, tolerance: float = 1e-3) -> dict:
    """Rollout and one-step errors of Touchline's engine on one trace (see the module docstring)."""
    params = params or ServerParams()
    world = _world(trace, params)
    _set(world, trace, 0)
    rollout = []
    for k in range(trace.steps):
        world.step(trace.commands[k], None)
        rollout.append(_errors(world, trace, k + 1))
    single = []
    for k in range(trace.steps):
        _set(world, trace, k)
        world.step(trace.commands[k], None)
        single.append(_errors(world, trace, k + 1))

    def worst(rows, key):
        if not rows:
            return 0.0, "", None
        index = int(np.argmax([r[key][0] for r in rows]))
        return rows[index][key][0], rows[index][key][1], int(trace.cycles[index + 1])

    def first_over(rows):
        for k, r in enumerate(rows):
            if r["position"][0] > tolerance or r["velocity"][0] > tolerance:
                return int(trace.cycles[k + 1])
        return None

    summary = {"name": trace.name, "steps": trace.steps, "players": len(trace.player_names)}
    for label, rows in (("rollout", rollout), ("step", single)):
        summary[label] = {
            key: dict(zip(("max", "object", "cycle"), worst(rows, key), strict=True))
            for key in ("position", "velocity", "body", "stamina")
        }
        summary[label]["first_cycle_over_tolerance"] = first_over(rows)
        summary[label]["steps_within_tolerance"] = sum(
            r["position"][0] <= tolerance and r["velocity"][0] <= tolerance for r in rows
        )
    summary["per_cycle"] = {
        "rollout_position": [r["position"][0] for r in rollout],
        "rollout_velocity": [r["velocity"][0] for r in rollout],
        "step_position": [r["position"][0] for r in single],
        "step_velocity": [r["velocity"][0] for r in single],
    }
    return summary


def format_table(summaries: list[dict], tolerance: float) -> str:
    header = (
        f"{'trace':<18} {'steps':>5} | {'rollout pos':>11} {'vel':>7} {'body':>7} {'first>tol':>9} |"
        f" {'step pos':>9} {'vel':>7} {'body':>7} {'ok steps':>9}  worst step object"
    )
    lines = [f"Touchline engine vs rcssserver (tolerance {tolerance:g} m, m/cycle); errors are maxima", header]
    lines.append("-" * len(header))
    for s in summaries:
        r, t = s["rollout"], s["step"]
        first = r["first_cycle_over_tolerance"]
        lines.append(
            f"{s['name']:<18} {s['steps']:>5} | {r['position']['max']:11.4f} {r['velocity']['max']:7.4f} "
            f"{r['body']['max']:7.2f} {first if first is not None else '-':>9} | {t['position']['max']:9.4f} "
            f"{t['velocity']['max']:7.4f} {t['body']['max']:7.2f} {t['steps_within_tolerance']:>4}/{s['steps']:<4}"
            f"  {t['position']['object']}@{t['position']['cycle']}"
        )
    return "\n".join(lines)


def _verbose(trace: golden.Trace, summary: dict) -> str:
    per = summary["per_cycle"]
    lines = [f"{trace.name}: cycle, command per player, step error (pos, vel), rollout error (pos, vel)"]
    for k in range(trace.steps):
        commands = " ".join(f"({int(c[0])},{c[1]:g},{c[2]:g})" for c in trace.commands[k])
        lines.append(
            f"{int(trace.cycles[k]):>5} {commands:<40} step {per['step_position'][k]:.4f} "
            f"{per['step_velocity'][k]:.4f}  rollout {per['rollout_position'][k]:.4f} {per['rollout_velocity'][k]:.4f}"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m sim.reference.compare", description=__doc__.split("\n")[0])
    parser.add_argument("paths", nargs="*", help="golden files (default: every trace in tests/golden)")
    parser.add_argument("--tolerance", type=float, default=1e-3)
    parser.add_argument("--params", help="a TOML file of server parameters for Touchline's engine")
    parser.add_argument("--json", action="store_true", help="the summaries as JSON (with per-cycle errors)")
    parser.add_argument("--verbose", action="append", default=[], help="per-cycle errors of this trace (repeat)")
    args = parser.parse_args(argv)
    params = ServerParams.from_toml(args.params) if args.params else ServerParams()
    paths = [Path(p) for p in args.paths] or sorted(golden.GOLDEN_DIR.glob("*.npz"))
    summaries, traces = [], {}
    for path in paths:
        try:
            item = golden.load(path)
        except golden.GoldenError as error:
            print(f"error: {error}", file=sys.stderr)
            return 2
        if isinstance(item, golden.Trace):
            traces[item.name] = item
            summaries.append(compare_trace(item, params, args.tolerance))
    if args.json:
        print(json.dumps(summaries, indent=1, default=lambda v: None if isinstance(v, float) and math.isnan(v) else v))
        return 0
    print(format_table(summaries, args.tolerance))
    for name in args.verbose:
        if name not in traces:
            print(f"error: no trace named {name!r}", file=sys.stderr)
            return 2
        print()
        print(_verbose(traces[name], next(s for s in summaries if s["name"] == name)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
