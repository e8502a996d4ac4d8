"""Rerun replays built from match logs (the source of truth): an .rrd can always be regenerated.

One recording per trial. Every time-varying entity is written with one ``send_columns`` call per
trial, on two timelines: ``cycle`` (sequence) and ``sim_time`` (duration, 100 ms a cycle). The
colours are ``sim.render``'s, the same as ``render_pitch``'s frames.

Entities:
- ``pitch/lines``, ``pitch/goals`` (static): pitch markings and the goals (the view's background is
  the grass);
- ``pitch/players``: player discs in team colours, labelled with their numbers;
- ``pitch/kickable``: each player's kickable area (the ball's centre within it can be kicked);
- ``pitch/bodies``: a line along each player's body direction;
- ``pitch/stamina/empty``, ``pitch/stamina/level``: a stamina bar under each player;
- ``pitch/view_cones`` (optional): each player's view cone (``view_width``, drawn 12 m long);
- ``pitch/ball`` and ``pitch/ball_trail`` (the last ``TRAIL`` cycles);
- ``pitch/scoreboard``: the trial, cycle, play state and score, above the pitch;
- ``match``: the trial's line-up, play state and outcome as a text document;
- ``referee``: trial start, events and the outcome as a text log;
- ``stamina/<player>``, ``action/type|power|direction/<player>``: scalars per player (players are
  named ``O1``, ``G1``, ``D2``: team and number).
"""

from __future__ import annotations

import math
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Sequence
from importlib import metadata
from pathlib import Path

import numpy as np

from sim import render
from sim.actions import ActionType
from sim.geometry import PITCH, Geometry
from sim.matchlog import MatchLog, StoredTrial, resimulate
from sim.params import ConfigError

TRAIL = 10  #: cycles of ball trail
CONE_LENGTH = 12.0  #: metres; the view cone is unbounded in the simulation, this is only how it is drawn
BODY_LINE = 1.5  #: metres from the player's centre
PLAYER_RADIUS = 0.6  #: metres: a player's disc (twice the body, to be seen on a whole pitch)
BALL_RADIUS = 0.35  #: metres (four times the ball)
STAMINA_BAR = (2.0, 1.6, 0.18)  #: metres: a stamina bar's length, its offset under the player, its half-thickness
#: a stamina bar's colour above half, above a quarter, and below
STAMINA_COLOURS = ((120, 230, 120, 255), (245, 165, 40, 255), (235, 60, 60, 255))
STAMINA_EMPTY = (40, 40, 40, 200)
APPLICATION = "touchline_replay"
ACTION_LEGEND = ", ".join(f"{int(a)} {a.name}" for a in ActionType)


def rgba(colour: tuple[int, ...], alpha: int = 255) -> tuple[int, int, int, int]:
    return (*colour[:3], alpha)


def rerun_version() -> str:
    return metadata.version("rerun-sdk")


def _pitch_lines(params) -> list[np.ndarray]:
    g = Geometry.of(params)
    half_length, half_width = g.half_length, g.half_width
    box_length, box_half = half_length - g.penalty_box_x, g.penalty_box_half_width
    goal_area_length, goal_area_half = g.goal_area_length, g.goal_area_half_width
    strips = [
        np.array(
            [
                [-half_length, -half_width],
                [half_length, -half_width],
                [half_length, half_width],
                [-half_length, half_width],
                [-half_length, -half_width],
            ]
        ),
        np.array([[0.0, -half_width], [0.0, half_width]]),
    ]
    angles = np.linspace(0, 2 * math.pi, 65)
    radius = g.centre_circle_radius
    strips.append(np.stack([radius * np.cos(angles), radius * np.sin(angles)], axis=1))
    for side in (-1, 1):
        x = side * half_length
        strips.append(
            np.array(
                [[x, -box_half], [x - side * box_length, -box_half], [x - side * box_length, box_half], [x, box_half]]
            )
        )
        strips.append(
            np.array(
                [
                    [x, -goal_area_half],
                    [x - side * goal_area_length, -goal_area_half],
                    [x - side * goal_area_length, goal_area_half],
                    [x, goal_area_half],
                ]
            )
        )
    return strips


def _goals(params) -> list[np.ndarray]:
    half_length, half_goal = params.pitch_length / 2, params.goal_width / 2
    return [
        np.array(
            [
                [side * half_length, -half_goal],
                [side * (half_length + params.goal_depth), -half_goal],
                [side * (half_length + params.goal_depth), half_goal],
                [side * half_length, half_goal],
            ]
        )
        for side in (-1, 1)
    ]


def seat_labels(header: dict) -> list[str]:
    return [
        ("G" if seat["goalie"] else "O" if seat["team"] == "offense" else "D") + str(seat["unum"])
        for seat in header["seats"]
    ]


def seat_colours(seats: list[dict]) -> np.ndarray:
    """(seats, 4) RGBA: ``sim.render``'s colour of each seat."""
    return np.array([rgba(render.player_colour(s["team"], s["goalie"])) for s in seats], dtype=np.uint8)


def blueprint():
    """The layout: the pitch left; the match panel, the stamina and chosen-action plots and the
    referee's log right. Each view's contents are entities ``log_static`` and ``log_frames`` write
    (tests/test_viewer.py checks them against a recording's entities)."""
    import rerun.blueprint as rrb

    g = PITCH
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial2DView(
                origin="pitch",
                name="Pitch",
                background=rgba(render.GRASS),
                visual_bounds=rrb.VisualBounds2D(
                    x_range=[-3.0, g.half_length + 3.5], y_range=[-g.half_width - 4.0, g.half_width + 2.0]
                ),
            ),
            rrb.Vertical(
                rrb.TextDocumentView(origin="match", name="Match"),
                rrb.TimeSeriesView(origin="stamina", name="Stamina"),
                rrb.Tabs(
                    rrb.TimeSeriesView(
                        origin="action/type",
                        name=f"Chosen action ({ACTION_LEGEND})",
                        axis_y=rrb.ScalarAxis(range=(-0.5, len(ActionType) - 0.5)),
                    ),
                    rrb.TimeSeriesView(origin="action/power", name="Action power"),
                    rrb.TimeSeriesView(origin="action/direction", name="Action direction"),
                ),
                rrb.TextLogView(origin="referee", name="Referee"),
                row_shares=[2, 2, 2, 1],
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )


def _circle(radius: float, points: int = 33) -> np.ndarray:
    angles = np.linspace(0.0, 2 * math.pi, points)
    return radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)


def log_static(rec, params, seats: list[dict], *, cones: bool = True) -> None:
    """The blueprint, the pitch, the goals and every entity's style (static): what a recording logs once."""
    rec.send_blueprint(blueprint())
    log_styles(
        rec,
        params,
        seat_labels({"seats": seats}),
        [str(seat["unum"]) for seat in seats],
        seat_colours(seats),
        cones=cones,
        scoreboard_at=(PITCH.half_length / 2, -PITCH.half_width - 2.5),
    )


def log_styles(
    rec,
    params,
    labels: list[str],
    numbers: list[str],
    colours: np.ndarray,
    *,
    cones: bool,
    scoreboard_at: tuple[float, float],
) -> None:
    """The pitch, the goals and every entity's style (static), for players named ``labels`` (the
    plots' series), numbered ``numbers`` (on their discs) and drawn in ``colours`` (RGBA rows)."""
    import rerun as rr

    seats = len(labels)
    rec.log(
        "pitch/lines",
        rr.LineStrips2D(_pitch_lines(params), colors=rgba(render.LINE), radii=0.12, draw_order=1.0),
        static=True,
    )
    rec.log(
        "pitch/goals", rr.LineStrips2D(_goals(params), colors=rgba(render.GOAL), radii=0.2, draw_order=1.0), static=True
    )
    rec.log(
        "pitch/players",
        rr.Points2D.from_fields(colors=colours, labels=numbers, radii=PLAYER_RADIUS, show_labels=True, draw_order=5.0),
        static=True,
    )
    kickable = params.player_size + params.ball_size + params.kickable_margin
    rec.log(
        "pitch/kickable",
        rr.Ellipses2D.from_fields(
            half_sizes=[(kickable, kickable)] * seats,
            colors=np.concatenate([colours[:, :3], np.full((seats, 1), 160, np.uint8)], axis=1),
            line_radii=0.05,
            draw_order=4.0,
        ),
        static=True,
    )
    rec.log(
        "pitch/bodies",
        rr.LineStrips2D.from_fields(colors=rgba(render.HEADING), radii=0.12, draw_order=6.0),
        static=True,
    )
    rec.log(
        "pitch/stamina/empty",
        rr.LineStrips2D.from_fields(colors=STAMINA_EMPTY, radii=STAMINA_BAR[2], draw_order=6.0),
        static=True,
    )
    rec.log("pitch/stamina/level", rr.LineStrips2D.from_fields(radii=STAMINA_BAR[2], draw_order=7.0), static=True)
    rec.log(
        "pitch/ball",
        rr.Points2D.from_fields(colors=rgba(render.BALL), radii=BALL_RADIUS, draw_order=8.0),
        static=True,
    )
    rec.log(
        "pitch/ball_trail",
        rr.LineStrips2D.from_fields(colors=rgba(render.BALL, 120), radii=0.1, draw_order=3.0),
        static=True,
    )
    rec.log(
        "pitch/scoreboard",
        rr.Points2D.from_fields(
            positions=[scoreboard_at], colors=(20, 20, 20, 255), radii=0.01, show_labels=True, draw_order=9.0
        ),
        static=True,
    )
    if cones:
        rec.log(
            "pitch/view_cones",
            rr.LineStrips2D.from_fields(
                colors=np.concatenate([colours[:, :3], np.full((seats, 1), 90, np.uint8)], axis=1),
                radii=0.05,
                draw_order=2.0,
            ),
            static=True,
        )
    for seat, label in enumerate(labels):
        rec.log(f"stamina/{label}", rr.SeriesLines(colors=colours[seat], names=label), static=True)
        rec.log(f"action/type/{label}", rr.SeriesPoints(colors=colours[seat], names=label), static=True)
        rec.log(f"action/power/{label}", rr.SeriesPoints(colors=colours[seat], names=label), static=True)
        rec.log(f"action/direction/{label}", rr.SeriesPoints(colors=colours[seat], names=label), static=True)


def stamina_colours(stamina: np.ndarray, stamina_max: float) -> np.ndarray:
    """RGBA per value: ``STAMINA_COLOURS`` above half, above a quarter, and below."""
    share = stamina / stamina_max
    return np.array(STAMINA_COLOURS, dtype=np.uint8)[np.where(share > 0.5, 0, np.where(share > 0.25, 1, 2))]


def log_frames(
    rec,
    times: list,
    params,
    labels: list[str],
    *,
    players: np.ndarray,
    ball: np.ndarray,
    body: np.ndarray,
    stamina: np.ndarray,
    scoreboard: Sequence[str],
    cones: bool = True,
    ball_before: np.ndarray | None = None,
) -> None:
    """Frames (one row per index in ``times``): players, their kickable areas, bodies, stamina bars
    and view cones, the ball and its trail, the scoreboard's text, stamina. ``ball_before`` holds
    the ball positions preceding the first frame (for the trail)."""
    import rerun as rr

    seats, frames = len(labels), players.shape[0]
    every = [seats] * frames
    where = players[:, :, :2].astype(np.float64)
    positions = where.reshape(-1, 2)
    rec.send_columns("pitch/players", indexes=times, columns=rr.Points2D.columns(positions=positions).partition(every))
    rec.send_columns("pitch/kickable", indexes=times, columns=rr.Ellipses2D.columns(centers=positions).partition(every))
    rec.send_columns("pitch/ball", indexes=times, columns=rr.Points2D.columns(positions=ball[:, :2]))
    radians = np.radians(body.astype(np.float64))
    heading = np.stack([np.cos(radians), np.sin(radians)], axis=2)
    body_strips = np.stack([where, where + BODY_LINE * heading], axis=2).reshape(-1, 2, 2)
    # strips go to rerun as one (strips, points, 2) array: its numpy path, not a conversion per strip
    rec.send_columns(
        "pitch/bodies", indexes=times, columns=rr.LineStrips2D.columns(strips=body_strips).partition(every)
    )
    length, below, _ = STAMINA_BAR
    start = where + np.array([-length / 2, below])
    share = np.clip(stamina.astype(np.float64) / params.stamina_max, 0.0, 1.0)
    full = np.stack([start, start + np.array([length, 0.0])], axis=2).reshape(-1, 2, 2)
    level = np.stack([start, start + np.stack([length * share, np.zeros_like(share)], axis=2)], axis=2)
    rec.send_columns(
        "pitch/stamina/empty", indexes=times, columns=rr.LineStrips2D.columns(strips=full).partition(every)
    )
    rec.send_columns(
        "pitch/stamina/level",
        indexes=times,
        columns=rr.LineStrips2D.columns(
            strips=level.reshape(-1, 2, 2), colors=stamina_colours(stamina.reshape(-1), params.stamina_max)
        ).partition(every),
    )
    history = ball[:, :2] if ball_before is None else np.concatenate((ball_before[:, :2], ball[:, :2]))
    # each trail TRAIL + 1 points, the first position repeated before the history starts
    history = np.concatenate((np.repeat(history[:1], TRAIL, axis=0), history)).astype(np.float64)
    before = len(history) - frames
    trails = np.lib.stride_tricks.sliding_window_view(history, TRAIL + 1, axis=0)[before - TRAIL :]
    trails = np.ascontiguousarray(trails.transpose(0, 2, 1))
    rec.send_columns("pitch/ball_trail", indexes=times, columns=rr.LineStrips2D.columns(strips=trails))
    rec.send_columns("pitch/scoreboard", indexes=times, columns=rr.Points2D.columns(labels=list(scoreboard)))
    if cones:
        half = math.radians(params.view_width / 2)
        left = np.stack([np.cos(radians - half), np.sin(radians - half)], axis=2) * CONE_LENGTH
        right = np.stack([np.cos(radians + half), np.sin(radians + half)], axis=2) * CONE_LENGTH
        cone = np.stack([where + left, where, where + right], axis=2).reshape(-1, 3, 2)
        rec.send_columns(
            "pitch/view_cones", indexes=times, columns=rr.LineStrips2D.columns(strips=cone).partition(every)
        )
    for seat, label in enumerate(labels):
        rec.send_columns(
            f"stamina/{label}", indexes=times, columns=rr.Scalars.columns(scalars=stamina[:, seat].astype(np.float64))
        )


def log_actions(rec, times: list, labels: list[str], actions: np.ndarray) -> None:
    """Chosen actions (type, power, direction) per player, one row per decision in ``times``."""
    import rerun as rr

    if not len(actions):
        return
    for seat, label in enumerate(labels):
        for k, name in enumerate(("type", "power", "direction")):
            rec.send_columns(
                f"action/{name}/{label}",
                indexes=times,
                columns=rr.Scalars.columns(scalars=actions[:, seat, k].astype(np.float64)),
            )


def log_texts(rec, times: list, texts: list[tuple[str, str]]) -> None:
    """Referee log lines (text, level), one per index in ``times``."""
    import rerun as rr

    if texts:
        rec.send_columns(
            "referee",
            indexes=times,
            columns=rr.TextLog.columns(text=[t[0] for t in texts], level=[t[1] for t in texts]),
        )


def log_documents(rec, times: list, documents: list[str]) -> None:
    """The match panel's markdown, one document per index in ``times``."""
    import rerun as rr

    if documents:
        rec.send_columns(
            "match",
            indexes=times,
            columns=rr.TextDocument.columns(text=documents, media_type=["text/markdown"] * len(documents)),
        )


def cycle_times(cycles: np.ndarray, step: float) -> list:
    """The ``cycle`` and ``sim_time`` time columns of these cycles."""
    import rerun as rr

    return [rr.TimeColumn("cycle", sequence=cycles), rr.TimeColumn("sim_time", duration=cycles * step)]


def outcome_text(outcome: str, scorer: Sequence | None = None) -> str:
    return outcome + (f" by {scorer[0]} {scorer[1]}" if scorer else "")


def scoreboard_text(trial: int, cycle: int, state: str, goals: int, trials: int) -> str:
    """The line above the pitch: trial, cycle, play state, and the offense's goals in the trials
    finished so far (this one included once it is over)."""
    return f"trial {trial}  |  cycle {cycle}  |  {state}  |  goals {goals} of {trials}"


def match_document(title: str, seats: list[dict], state: str, tally: dict[str, int] | None = None) -> str:
    """The match panel: the title, each seat's player and policy, the play state, the outcomes so far."""
    lines = [f"### {title}", "", f"**{state}**", "", "| player | team | policy |", "|---|---|---|"]
    for label, seat in zip(seat_labels({"seats": seats}), seats, strict=True):
        lines.append(f"| {label} | {'goalie' if seat['goalie'] else seat['team']} | `{seat['policy']}` |")
    if tally:
        lines += ["", "| outcome | trials |", "|---|---|", *(f"| {name} | {count} |" for name, count in tally.items())]
    return "\n".join(lines)


def trial_texts(info: dict, policies: str) -> list[tuple[int, str, str]]:
    """A trial's referee log: its start, its events and its outcome, as (cycle, text, level)."""
    texts = [(0, f"trial {info['trial']} (seed {info['seed']}): {policies}", "INFO")]
    texts += [(cycle, text, "INFO") for cycle, text in info["events"] if text != info["outcome"]]
    texts.append(
        (info["cycles"], f"{outcome_text(info['outcome'], info.get('scorer'))} after {info['cycles']} cycles", "WARN")
    )
    return texts


def record_trial(trial: StoredTrial, path: str | Path, *, cones: bool = True, title: str | None = None) -> Path:
    """Write one trial's recording to ``path`` (.rrd)."""
    import rerun as rr

    header, info, arrays = trial.header, trial.info, trial.arrays
    if "players" not in arrays:
        raise ConfigError("this match log holds outcomes only (match_logs were off): nothing to render")
    params, seats = trial.params, header["seats"]
    labels = seat_labels(header)
    players, actions = arrays["players"], arrays["actions"]
    cycles = np.arange(players.shape[0])
    step = params.simulator_step_ms / 1000.0

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    recording_id = title or f"{header.get('tournament', 'match')}/{header.get('pairing', '')}/trial {info['trial']}"
    rec = rr.RecordingStream(APPLICATION, recording_id=recording_id)
    rec.save(path)
    rec.send_recording_name(recording_id)
    rec.send_property(
        "touchline",
        rr.AnyValues(
            schema_version=header["schema_version"],
            trial=info["trial"],
            seed=str(info["seed"]),
            outcome=info["outcome"],
            rerun_sdk=rerun_version(),
            policies=[s["policy"] for s in seats],
        ),
    )
    log_static(rec, params, seats, cones=cones)
    outcome = outcome_text(info["outcome"], info.get("scorer"))
    goal = int(info["outcome"] == "GOAL")
    last = len(cycles) - 1
    scoreboard = [
        scoreboard_text(info["trial"], c, outcome if c == last else "in play", goal if c == last else 0, int(c == last))
        for c in range(len(cycles))
    ]
    # one column per entity for the whole trial
    log_frames(
        rec,
        cycle_times(cycles, step),
        params,
        labels,
        players=players,
        ball=arrays["ball"],
        body=arrays["body"],
        stamina=arrays["stamina"],
        scoreboard=scoreboard,
        cones=cones,
    )
    log_actions(rec, cycle_times(cycles[:-1], step), labels, actions)
    policies = ", ".join(f"{label}={seat['policy']}" for label, seat in zip(labels, seats, strict=True))
    texts = trial_texts(info, policies)
    log_texts(rec, cycle_times(np.array([t[0] for t in texts]), step), [t[1:] for t in texts])
    heading = f"{recording_id} (seed {info['seed']})"
    log_documents(
        rec,
        cycle_times(np.array([0, last]), step),
        [
            match_document(heading, seats, "in play"),
            match_document(heading, seats, f"{outcome} after {info['cycles']} cycles"),
        ],
    )
    rec.flush()
    rec.disconnect()
    return path


# -- finding trials ------------------------------------------------------------------------------------
def open_reference(reference: str, base: Path) -> tuple[MatchLog, int]:
    """``path/to/log.npz#trial`` (relative to ``base``) -> (open match log, trial number)."""
    file_part, _, trial = reference.partition("#")
    path = Path(file_part) if Path(file_part).is_absolute() else base / file_part
    log = MatchLog(path)
    return log, int(trial) if trial else log.trials[0]


def select_trials(
    target: str, *, pairing: str | None = None, trial: int | None = None, limit: int | None = 5
) -> list[tuple[str, StoredTrial, dict | None]]:
    """The trials a replay reference names: a match log (``file.npz`` or ``file.npz#K``), or a
    tournament file / results store narrowed by ``pairing`` (offense line-up name, ``"O v D"`` or
    the pairing id) and ``trial``. Returns (title, stored trial, stored row or None)."""
    file_part = target.partition("#")[0]
    if file_part.endswith(".npz"):
        log = MatchLog(file_part)
        numbers = (
            [int(target.partition("#")[2])]
            if "#" in target
            else ([trial] if trial is not None else log.trials[:limit] if limit else log.trials)
        )
        return [(f"{Path(file_part).stem} trial {k}", log.trial(k), None) for k in numbers]
    from league.report import load_results

    results = load_results(target)
    pairings = {p["id"]: p for p in results.pairings}
    chosen = [
        p
        for p in results.pairings
        if pairing is None or pairing in (p["offense"], f"{p['offense']} v {p['defense']}", str(p["id"]))
    ]
    if not chosen:
        names = "; ".join(f"{p['id']}: {p['offense']} v {p['defense']}" for p in results.pairings)
        raise ConfigError(f"no pairing {pairing!r} in {results.store} (pairings: {names})")
    ids = {p["id"] for p in chosen}
    rows = [r for r in results.trials if r["pairing_id"] in ids and (trial is None or r["trial"] == trial)]
    if not rows:
        raise ConfigError(f"no stored trial {trial} for {pairing or 'this tournament'} in {results.store}")
    if not any(r["match_log"] for r in rows):
        raise ConfigError(f"{results.store}: these trials have no match logs (match_logs = false)")
    if limit and trial is None:
        rows = rows[:limit]
    selected, opened = [], {}
    for row in rows:
        if not row["match_log"]:
            continue
        file_name = row["match_log"].partition("#")[0]
        if file_name not in opened:
            opened[file_name] = open_reference(row["match_log"], results.store.parent)[0]
        p = pairings[row["pairing_id"]]
        title = f"{results.name}/{p['offense']} v {p['defense']}/trial {row['trial']}"
        selected.append((title, opened[file_name].trial(row["trial"]), row))
    return selected


def check(stored: StoredTrial, row: dict | None = None) -> list[str]:
    """Re-simulate a stored trial; returns the differences (none when it replays bit for bit), or
    why it cannot be verified."""
    if "actions" not in stored.arrays or not stored.info.get("state_digest"):
        return ["cannot verify: its match log holds the outcome only (no commands or no state digest)"]
    record, digest = resimulate(stored.config, stored.params, stored.info["seed"], stored.arrays["actions"])
    problems = []
    if record.outcome.name != stored.info["outcome"] or record.cycles != stored.info["cycles"]:
        problems.append(
            f"outcome {record.outcome.name} after {record.cycles} cycles, stored "
            f"{stored.info['outcome']} after {stored.info['cycles']}"
        )
    if digest != stored.info["state_digest"]:
        problems.append("state digest differs")
    if row is not None and (row["outcome"], row["cycles"]) != (stored.info["outcome"], stored.info["cycles"]):
        problems.append(f"the store says {row['outcome']} after {row['cycles']} cycles")
    return problems


def rerun_executable() -> str:
    beside = Path(sys.executable).parent / "rerun"
    return str(beside) if beside.exists() else (shutil.which("rerun") or "rerun")


def open_viewer(files: list[Path]) -> int:
    """Open recordings in the Rerun viewer, bound to loopback only; returns the viewer's exit status."""
    try:
        return subprocess.call([rerun_executable(), "--bind", "127.0.0.1", *map(str, files)])
    except OSError as error:
        raise ConfigError(f"cannot start the Rerun viewer ({error}); --save writes the .rrd files instead") from error


def temporary_folder() -> Path:
    return Path(tempfile.mkdtemp(prefix="touchline-replay-"))


__all__ = ["check", "open_viewer", "record_trial", "rerun_version", "select_trials"]
