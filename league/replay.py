"""Rerun replays built from match logs (the source of truth): an .rrd can always be regenerated.

One recording per trial. Every time-varying entity is written with one ``send_columns`` call per
trial, on two timelines: ``cycle`` (sequence) and ``sim_time`` (duration, 100 ms a cycle).

Entities:
- ``pitch/lines``, ``pitch/goals`` (static): pitch markings and the goals;
- ``pitch/players``: players in team colours, labelled with their unums (``O1``, ``G1``, ``D2``);
- ``pitch/bodies``: a short line along each player's body direction;
- ``pitch/view_cones`` (optional): each player's view cone (``view_width``, drawn 12 m long);
- ``pitch/ball`` and ``pitch/ball_trail`` (the last ``TRAIL`` cycles);
- ``referee``: trial start, events and the outcome as a text log;
- ``stamina/<player>``, ``action/<player>/type|power|direction``: scalars per player.
"""

from __future__ import annotations

import math
import shutil
import subprocess
import sys
import tempfile
from importlib import metadata
from pathlib import Path

import numpy as np

from sim.actions import ActionType
from sim.geometry import PITCH, Geometry
from sim.matchlog import MatchLog, StoredTrial, resimulate
from sim.params import ConfigError

TRAIL = 10  #: cycles of ball trail
CONE_LENGTH = 12.0  #: metres; the view cone is unbounded in the simulation, this is only how it is drawn
BODY_LINE = 1.5  #: metres
COLOURS = {"offense": (240, 200, 40, 255), "goalie": (40, 90, 200, 255), "defense": (200, 50, 50, 255)}
BALL_COLOUR = (250, 250, 250, 255)
LINE_COLOUR = (230, 240, 230, 255)
APPLICATION = "touchline_replay"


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


def _blueprint(labels: list[str]):
    import rerun.blueprint as rrb

    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial2DView(
                origin="pitch",
                name="Pitch",
                visual_bounds=rrb.VisualBounds2D(
                    x_range=[-3.0, PITCH.half_length + 3.5], y_range=[-PITCH.half_width - 2.0, PITCH.half_width + 2.0]
                ),
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="stamina", name="Stamina"),
                rrb.TimeSeriesView(origin="action", name="Chosen action", contents=["action/*/type"]),
                rrb.TextLogView(origin="referee", name="Referee"),
                row_shares=[2, 2, 1],
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )


def seat_colours(seats: list[dict]) -> np.ndarray:
    return np.array([COLOURS["goalie" if s["goalie"] else s["team"]] for s in seats], dtype=np.uint8)


def log_static(rec, params, labels: list[str], colours: np.ndarray, *, cones: bool = True) -> None:
    """The pitch, the goals and every entity's style (static): what a recording logs once."""
    import rerun as rr

    rec.send_blueprint(_blueprint(labels))
    rec.log("pitch/lines", rr.LineStrips2D(_pitch_lines(params), colors=LINE_COLOUR, radii=0.08), static=True)
    rec.log("pitch/goals", rr.LineStrips2D(_goals(params), colors=(255, 255, 255, 255), radii=0.15), static=True)
    rec.log(
        "pitch/players",
        rr.Points2D.from_fields(colors=colours, labels=labels, radii=max(params.player_size, 0.5), show_labels=True),
        static=True,
    )
    rec.log("pitch/ball", rr.Points2D.from_fields(colors=BALL_COLOUR, radii=max(params.ball_size, 0.35)), static=True)
    rec.log("pitch/ball_trail", rr.LineStrips2D.from_fields(colors=(250, 250, 250, 120), radii=0.1), static=True)
    rec.log("pitch/bodies", rr.LineStrips2D.from_fields(colors=colours, radii=0.12), static=True)
    if cones:
        rec.log(
            "pitch/view_cones",
            rr.LineStrips2D.from_fields(
                colors=np.concatenate([colours[:, :3], np.full((len(labels), 1), 70, np.uint8)], axis=1), radii=0.05
            ),
            static=True,
        )
    action_names = ", ".join(f"{int(a)} {a.name}" for a in ActionType)
    for seat, label in enumerate(labels):
        rec.log(f"stamina/{label}", rr.SeriesLines(colors=colours[seat], names=label), static=True)
        rec.log(
            f"action/{label}/type",
            rr.SeriesPoints(colors=colours[seat], names=f"{label} ({action_names})"),
            static=True,
        )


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
    cones: bool = True,
    ball_before: np.ndarray | None = None,
) -> None:
    """Frames (one row per index in ``times``): players, bodies, view cones, the ball and its trail,
    stamina. ``ball_before`` holds the ball positions preceding the first frame (for the trail)."""
    import rerun as rr

    seats, frames = len(labels), players.shape[0]
    positions = players[:, :, :2].reshape(-1, 2)
    rec.send_columns(
        "pitch/players", indexes=times, columns=rr.Points2D.columns(positions=positions).partition([seats] * frames)
    )
    rec.send_columns("pitch/ball", indexes=times, columns=rr.Points2D.columns(positions=ball[:, :2]))
    radians = np.radians(body.astype(np.float64))
    heading = np.stack([np.cos(radians), np.sin(radians)], axis=2)
    tips = players[:, :, :2] + BODY_LINE * heading
    body_strips = np.stack([players[:, :, :2], tips], axis=2).reshape(-1, 2, 2)
    rec.send_columns(
        "pitch/bodies",
        indexes=times,
        columns=rr.LineStrips2D.columns(strips=list(body_strips)).partition([seats] * frames),
    )
    history = ball[:, :2] if ball_before is None else np.concatenate((ball_before[:, :2], ball[:, :2]))
    before = len(history) - frames
    trails = [history[max(0, before + k - TRAIL) : before + k + 1] for k in range(frames)]
    rec.send_columns("pitch/ball_trail", indexes=times, columns=rr.LineStrips2D.columns(strips=trails))
    if cones:
        half = math.radians(params.view_width / 2)
        left = np.stack([np.cos(radians - half), np.sin(radians - half)], axis=2) * CONE_LENGTH
        right = np.stack([np.cos(radians + half), np.sin(radians + half)], axis=2) * CONE_LENGTH
        origin = players[:, :, :2]
        cone = np.stack([origin + left, origin, origin + right], axis=2).reshape(-1, 3, 2)
        rec.send_columns(
            "pitch/view_cones",
            indexes=times,
            columns=rr.LineStrips2D.columns(strips=list(cone)).partition([seats] * frames),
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
                f"action/{label}/{name}",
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


def cycle_times(cycles: np.ndarray, step: float) -> list:
    """The ``cycle`` and ``sim_time`` time columns of these cycles."""
    import rerun as rr

    return [rr.TimeColumn("cycle", sequence=cycles), rr.TimeColumn("sim_time", duration=cycles * step)]


def trial_texts(info: dict, policies: str) -> list[tuple[int, str, str]]:
    """A trial's referee log: its start, its events and its outcome, as (cycle, text, level)."""
    texts = [(0, f"trial {info['trial']} (seed {info['seed']}): {policies}", "INFO")]
    texts += [(cycle, text, "INFO") for cycle, text in info["events"] if text != info["outcome"]]
    scorer = f" by {info['scorer'][0]} {info['scorer'][1]}" if info.get("scorer") else ""
    texts.append((info["cycles"], f"{info['outcome']}{scorer} after {info['cycles']} cycles", "WARN"))
    return texts


def record_trial(trial: StoredTrial, path: str | Path, *, cones: bool = True, title: str | None = None) -> Path:
    """Write one trial's recording to ``path`` (.rrd)."""
    import rerun as rr

    header, info, arrays = trial.header, trial.info, trial.arrays
    if "players" not in arrays:
        raise ConfigError("this match log holds outcomes only (match_logs were off): nothing to render")
    params = trial.params
    labels = seat_labels(header)
    players, actions = arrays["players"], arrays["actions"]
    cycles = np.arange(players.shape[0])
    step = params.simulator_step_ms / 1000.0
    colours = seat_colours(header["seats"])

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
            policies=[s["policy"] for s in header["seats"]],
        ),
    )
    log_static(rec, params, labels, colours, cones=cones)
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
        cones=cones,
    )
    log_actions(rec, cycle_times(cycles[:-1], step), labels, actions)
    policies = ", ".join(f"{label}={seat['policy']}" for label, seat in zip(labels, header["seats"], strict=True))
    texts = trial_texts(info, policies)
    log_texts(rec, cycle_times(np.array([t[0] for t in texts]), step), [t[1:] for t in texts])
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
    """Re-simulate a stored trial; returns the differences (none when it replays bit for bit)."""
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
    """Open recordings in the Rerun viewer, bound to loopback only."""
    return subprocess.call([rerun_executable(), "--bind", "127.0.0.1", *map(str, files)])


def temporary_folder() -> Path:
    return Path(tempfile.mkdtemp(prefix="touchline-replay-"))


__all__ = ["check", "open_viewer", "record_trial", "rerun_version", "select_trials"]
