"""Rerun replays of full matches (``sim.match_log``), drawn with the HFO replays' functions
(``league.replay``): the same entities, styles and timelines, on the whole pitch.

One recording per match, every time-varying entity written with one ``send_columns`` call, on the
``cycle`` (server cycles, stopped ones included) and ``sim_time`` timelines. Entities:

- ``pitch/lines``, ``pitch/goals`` (static): the whole pitch's markings (halfway line, centre
  circle, penalty and goal areas) and both goals;
- ``pitch/players``: discs numbered with the uniform numbers, in ``sim.render.side_colour``'s
  colours (left team red, its goalie yellow; right team blue, its goalie cyan);
- ``pitch/kickable``, ``pitch/bodies``, ``pitch/stamina/empty|level``, ``pitch/view_cones``
  (optional), ``pitch/ball``, ``pitch/ball_trail``: as in an HFO replay;
- ``pitch/scoreboard``: above the pitch, the teams and score, the half, the clock (its cycle and,
  while it stands, the stoppage cycles) and the play mode;
- ``match``: the match panel (teams, colours, score, play mode, the rules, the calls so far),
  rewritten at every call;
- ``referee``: the referee's messages as they are made (play modes, goals, half time, the
  goalies' catches), a text log;
- ``stamina/<player>``, ``action/type|power|direction/<player>``: scalars per player (``L1`` ...
  ``R11``: side and number).
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

from league.replay import (
    ACTION_LEGEND,
    APPLICATION,
    cycle_times,
    log_actions,
    log_documents,
    log_frames,
    log_styles,
    log_texts,
    rerun_version,
    rgba,
)
from sim import render
from sim.actions import ActionType
from sim.geometry import PITCH
from sim.match import PlayMode
from sim.match_log import FullMatchLog

SCOREBOARD_AT = (0.0, -PITCH.half_width - 2.5)  #: metres: the scoreboard's place, above the pitch's middle


def player_labels(log: FullMatchLog) -> list[str]:
    left, right = log.counts
    return [f"L{k}" for k in range(1, left + 1)] + [f"R{k}" for k in range(1, right + 1)]


def player_colours(log: FullMatchLog) -> np.ndarray:
    """(players, 4) RGBA in ``sim.render.side_colour``'s colours (each team's first player its goalie
    when the match has goalies)."""
    left, right = log.counts
    goalies = log.header["goalies"]
    colours = [render.side_colour(1, goalies and k == 0) for k in range(left)]
    colours += [render.side_colour(-1, goalies and k == 0) for k in range(right)]
    return np.array([rgba(c) for c in colours], dtype=np.uint8)


def blueprint():
    """The whole pitch left; the match panel, the referee's log, the stamina and the chosen-action
    plots right (tests/test_viewer.py checks every view against a recording's entities)."""
    import rerun.blueprint as rrb

    g = PITCH
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial2DView(
                origin="pitch",
                name="Pitch",
                background=rgba(render.GRASS),
                visual_bounds=rrb.VisualBounds2D(
                    x_range=[-g.half_length - 4.0, g.half_length + 4.0],
                    y_range=[-g.half_width - 4.5, g.half_width + 3.0],
                ),
            ),
            rrb.Vertical(
                rrb.TextDocumentView(origin="match", name="Match"),
                rrb.TextLogView(origin="referee", name="Referee"),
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
                row_shares=[3, 2, 2, 2],
            ),
            column_shares=[3, 1],
        ),
        collapse_panels=True,
    )


def half_name(time: int, rules) -> str:
    """The half the clock is in: ``1st half``, ``2nd half`` ..., ``extra half 1`` ... (the clock at a
    half's end, waiting for the next kick-off, is shown in the next half; the normal time's end in
    the last normal half)."""
    if time <= rules.normal_time or rules.extra_half_time <= 0:
        half = min(time // rules.half_time, rules.nr_normal_halfs - 1) + 1
        return {1: "1st half", 2: "2nd half", 3: "3rd half"}.get(half, f"{half}th half")
    return f"extra half {min((time - rules.normal_time) // rules.extra_half_time, rules.nr_extra_halfs - 1) + 1}"


def clock_text(time: int, stoppage: int) -> str:
    return f"cycle {time}" + (f" +{stoppage}" if stoppage else "")


def scoreboard_texts(log: FullMatchLog) -> list[str]:
    """The line above the pitch for every row: teams and score, half, clock and play mode."""
    left, right = log.teams
    rules, arrays = log.rules, log.arrays
    names = [mode.log_name for mode in PlayMode]
    return [
        f"{left} {a} : {b} {right}  |  {half_name(int(t), rules)}  |  {clock_text(int(t), int(s))}  |  {names[m]}"
        for (a, b), t, s, m in zip(
            arrays["score"].tolist(), arrays["time"], arrays["stoppage"], arrays["mode"].tolist(), strict=True
        )
    ]


def match_document(log: FullMatchLog, row: int, title: str) -> str:
    """The match panel at ``row``: teams and colours, the score, the play mode and clock, the rules
    and the calls made so far."""
    header, arrays = log.header, log.arrays
    (left, right), (nl, nr) = log.teams, log.counts
    a, b = arrays["score"][row].tolist()
    mode = PlayMode(int(arrays["mode"][row])).log_name
    rules = log.rules
    lines = [
        f"### {title}",
        "",
        f"**{left} {a} : {b} {right}**",
        "",
        f"{mode}, {half_name(int(arrays['time'][row]), rules)}, "
        f"{clock_text(int(arrays['time'][row]), int(arrays['stoppage'][row]))} (server cycle {row} of {log.cycles})",
        "",
        "| side | team | players | colours |",
        "|---|---|---|---|",
        f"| left | `{left}` | {nl} | red, goalie yellow |",
        f"| right | `{right}` | {nr} | blue, goalie cyan |",
        "",
        f"seed {header['seed']}; halves of {rules.half_time} cycles x {rules.nr_normal_halfs}, extra "
        f"{rules.extra_half_time} x {rules.nr_extra_halfs}" + ("; deterministic" if header["deterministic"] else ""),
    ]
    tally = Counter(call[3] for call in header["calls"] if call[0] <= row)
    if tally:
        lines += ["", "| call | times |", "|---|---|", *(f"| {name} | {count} |" for name, count in tally.items())]
    return "\n".join(lines)


def referee_texts(log: FullMatchLog) -> list[tuple[int, str, str]]:
    """The referee's messages as (row, text, level): goals and the end as warnings, the goalies'
    catches as debug lines, the rest (play modes, half time) as information."""
    texts = []
    for row, time, text in log.header["messages"]:
        level = "WARN" if text.startswith(("goal_", "time_up")) else "DEBUG" if text.startswith("goalie_") else "INFO"
        texts.append((row, f"{clock_text(time, int(log.arrays['stoppage'][row]))}: {text}", level))
    left, right = log.teams
    a, b = log.score
    texts.append((log.cycles, f"final score: {left} {a} : {b} {right} after {log.cycles} server cycles", "WARN"))
    return texts


def record_match(log: FullMatchLog, path: str | Path, *, cones: bool = True, title: str | None = None) -> Path:
    """Write one match's recording to ``path`` (.rrd)."""
    import rerun as rr

    header, arrays, params = log.header, log.arrays, log.params
    labels, colours = player_labels(log), player_colours(log)
    left, right = log.counts
    numbers = [str(k) for k in range(1, left + 1)] + [str(k) for k in range(1, right + 1)]
    rows = np.arange(log.cycles + 1)
    step = params.simulator_step_ms / 1000.0
    title = title or f"{log.teams[0]} v {log.teams[1]} (seed {header['seed']})"

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rec = rr.RecordingStream(APPLICATION, recording_id=title)
    rec.save(path)
    rec.send_recording_name(title)
    rec.send_property(
        "touchline",
        rr.AnyValues(
            format=header["format"],
            schema_version=header["schema_version"],
            teams=list(log.teams),
            score=list(log.score),
            seed=str(header["seed"]),
            rerun_sdk=rerun_version(),
        ),
    )
    rec.send_blueprint(blueprint())
    log_styles(rec, params, labels, numbers, colours, cones=cones, scoreboard_at=SCOREBOARD_AT)
    log_frames(
        rec,
        cycle_times(rows, step),
        params,
        labels,
        players=arrays["players"],
        ball=arrays["ball"],
        body=arrays["body"],
        stamina=arrays["stamina"],
        scoreboard=scoreboard_texts(log),
        cones=cones,
    )
    log_actions(rec, cycle_times(rows[:-1], step), labels, arrays["commands"])
    texts = referee_texts(log)
    log_texts(rec, cycle_times(np.array([t[0] for t in texts]), step), [t[1:] for t in texts])
    panels = sorted({0, log.cycles, *(call[0] for call in header["calls"])})
    log_documents(rec, cycle_times(np.array(panels), step), [match_document(log, row, title) for row in panels])
    rec.flush()
    rec.disconnect()
    return path


__all__ = ["blueprint", "player_colours", "player_labels", "record_match", "scoreboard_texts"]
