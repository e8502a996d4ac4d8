"""``touchline serve --live``: a running session streamed to Rerun, drawn as replays are.

``LiveStream`` takes cycle records (``sim.trial.cycle_record``, one after every cycle): it is a
``sim.server.MatchServer`` sink, and an in-process run streams the same way through the trial
loop's observer, ``run_trials(..., observers=[sim.trial.CycleRecords(LiveStream(...))])``. It draws
with league.replay's functions and entity layout (pitch, players, kickable areas, bodies, stamina
bars, view cones, ball and trail, scoreboard, match panel, stamina, chosen actions, referee log), so
a live session and a replay look the same; the scoreboard counts the session's goals and the match
panel its outcomes. Frames
are batched: one ``send_columns`` per entity every ``interval`` seconds of wall time and at each
trial's end, never a call per entity per cycle, so streaming costs the session the same small share
of its time however fast it runs.

Timelines: ``session_cycle`` (cycles since the session began: the one to follow live), ``trial``,
``cycle`` (within the trial) and ``sim_time``. Frames start at cycle 1 (the sink sees the state
after each cycle, not the placement).

The recording goes to an .rrd file (``save``) or to a viewer: ``spawn_viewer`` starts
``rerun --bind 127.0.0.1`` (loopback only) and the stream connects to it over gRPC.
"""

from __future__ import annotations

import subprocess
import time
from pathlib import Path

import numpy as np

from league import replay
from league.replay import (
    cycle_times,
    log_actions,
    log_documents,
    log_frames,
    log_static,
    log_texts,
    match_document,
    scoreboard_text,
    seat_labels,
)
from sim.hfo import HFOConfig
from sim.params import ServerParams

VIEWER_PORT = 9876  #: the Rerun viewer's default gRPC port


def spawn_viewer(port: int = VIEWER_PORT) -> str:
    """Start a Rerun viewer bound to 127.0.0.1 (detached: it outlives the server) and return the
    URL to stream to. A viewer already on ``port`` is used as it is (the new one exits)."""
    subprocess.Popen(
        [replay.rerun_executable(), "--bind", "127.0.0.1", "--port", str(port)],
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    return f"rerun+http://127.0.0.1:{port}/proxy"


class LiveStream:
    """Streams cycle records to a Rerun recording (``save`` path or viewer ``url``)."""

    def __init__(
        self,
        config: HFOConfig,
        params: ServerParams,
        policies: list[str],
        *,
        save: str | Path | None = None,
        url: str | None = None,
        cones: bool = True,
        interval: float = 0.25,
        title: str = "touchline serve",
    ):
        import rerun as rr

        self.params, self.cones, self.interval = params, cones, interval
        self.flushed = time.monotonic()
        seats = [
            {"team": spec.team, "unum": spec.unum, "goalie": spec.goalie, "policy": name}
            for spec, name in zip(config.seat_specs(), policies, strict=True)
        ]
        self.labels = seat_labels({"seats": seats})
        self.step = params.simulator_step_ms / 1000.0
        self.rec = rr.RecordingStream(replay.APPLICATION, recording_id=title)
        if save is not None:
            Path(save).parent.mkdir(parents=True, exist_ok=True)
            self.rec.save(save)
        else:
            self.rec.connect_grpc(url or spawn_viewer())
        self.rec.send_recording_name(title)
        self.rec.send_property(
            "touchline",
            rr.AnyValues(
                live=True,
                rerun_sdk=replay.rerun_version(),
                seed=str(config.seed),
                policies=policies,
                hfo=f"{config.offense}v{config.defense}",
            ),
        )
        log_static(self.rec, params, seats, cones=cones)
        self.seats, self.title = seats, title
        self.tally: dict[str, int] = {}  # outcome -> trials of the session ended so far
        self.documents: list[tuple[int, int, int, str]] = []  # (session cycle, trial, cycle, markdown)
        self.policies = ", ".join(f"{label}={name}" for label, name in zip(self.labels, policies, strict=True))
        self.session_cycle = 0
        self.trial: int | None = None
        self.frames: list[dict] = []
        self.texts: list[tuple[int, int, int, str, str]] = []  # (session cycle, trial, cycle, text, level)
        self.ball_before = np.zeros((0, 2))

    def _times(self, session: np.ndarray, trials: np.ndarray, cycles: np.ndarray) -> list:
        import rerun as rr

        return [
            rr.TimeColumn("session_cycle", sequence=session),
            rr.TimeColumn("trial", sequence=trials),
            *cycle_times(cycles, self.step),
        ]

    def __call__(self, record: dict) -> None:
        if record["trial"] != self.trial:
            self.flush()
            self.trial, self.ball_before = record["trial"], np.zeros((0, 2))
            self.texts.append(
                (self.session_cycle, record["trial"], 0, f"trial {record['trial']}: {self.policies}", "INFO")
            )
            self.documents.append(
                (self.session_cycle, record["trial"], 0, self._document(f"trial {record['trial']}: in play"))
            )
        self.session_cycle += 1
        over = record["status"] != "IN_GAME"
        if over:
            self.tally[record["status"]] = self.tally.get(record["status"], 0) + 1
        scoreboard = scoreboard_text(
            record["trial"],
            record["cycle"],
            record["status"] if over else "in play",
            self.tally.get("GOAL", 0),
            sum(self.tally.values()),
        )
        self.frames.append({**record, "session_cycle": self.session_cycle, "scoreboard": scoreboard})
        for text in record["events"]:
            if text != record["status"]:
                self.texts.append((self.session_cycle, record["trial"], record["cycle"], text, "INFO"))
        if record["status"] != "IN_GAME":
            self.texts.append(
                (
                    self.session_cycle,
                    record["trial"],
                    record["cycle"],
                    f"{record['status']} after {record['cycle']} cycles",
                    "WARN",
                )
            )
            self.documents.append(
                (
                    self.session_cycle,
                    record["trial"],
                    record["cycle"],
                    self._document(f"trial {record['trial']}: {record['status']} after {record['cycle']} cycles"),
                )
            )
        if record["status"] != "IN_GAME" or time.monotonic() - self.flushed >= self.interval:
            self.flush()

    def _document(self, state: str) -> str:
        return match_document(self.title, self.seats, state, dict(self.tally))

    def flush(self) -> None:
        """Send the frames and log lines collected since the last flush."""
        self.flushed = time.monotonic()
        if self.frames:
            frames = self.frames
            session = np.array([f["session_cycle"] for f in frames])
            trials = np.array([f["trial"] for f in frames])
            cycles = np.array([f["cycle"] for f in frames])
            ball = np.stack([np.concatenate((f["ball"], f["ball_velocity"])) for f in frames])
            players = np.stack([np.concatenate((f["players"], f["player_velocities"]), axis=1) for f in frames])
            times = self._times(session, trials, cycles)
            log_frames(
                self.rec,
                times,
                self.params,
                self.labels,
                players=players,
                ball=ball,
                body=np.stack([f["body_angles"] for f in frames]),
                stamina=np.stack([f["stamina"] for f in frames]),
                scoreboard=[f["scoreboard"] for f in frames],
                cones=self.cones,
                ball_before=self.ball_before,
            )
            # the command executed in cycle c was decided at cycle c - 1, as in replays
            log_actions(
                self.rec,
                self._times(session - 1, trials, cycles - 1),
                self.labels,
                np.stack([f["actions"] for f in frames]),
            )
            self.ball_before = np.concatenate((self.ball_before, ball[:, :2]))[-replay.TRAIL :]
            self.frames = []
        if self.texts:
            columns = np.array([t[:3] for t in self.texts])
            log_texts(self.rec, self._times(columns[:, 0], columns[:, 1], columns[:, 2]), [t[3:] for t in self.texts])
            self.texts = []
        if self.documents:
            columns = np.array([d[:3] for d in self.documents])
            log_documents(
                self.rec, self._times(columns[:, 0], columns[:, 1], columns[:, 2]), [d[3] for d in self.documents]
            )
            self.documents = []

    def close(self) -> None:
        self.flush()
        self.rec.flush()
        self.rec.disconnect()


__all__ = ["LiveStream", "spawn_viewer"]
