"""Touchline's match referees fed a match recorded on rcssserver, show by show.

``check(recorded)`` replays a golden match file (``sim.reference.record_match``): before each show
the ``sim.match.Match`` is set to the previous show's state (positions, velocities, body angles,
the play mode, the clock and the score), it hears of the show's kicks, tackles, catches and touches
as rcssserver's state bits report them (at the previous show's positions, as rcssserver executes a
command when it arrives), the objects are put where the show has them, and the referees judge. The
play mode they set is compared with the show's, and so are the score and, where the referee put the
ball somewhere, the ball.

What a game log cannot say is left out and counted, never guessed:
- where the ball was before a referee moved it, when the ball was also kicked in that cycle (the
  kick's push is not in the log); without a kick the ball's place is the last show's plus its
  velocity, up to rcssserver's ball noise: a call that the noise could have turned is counted as
  ``open`` (the ball within ``ball_rand * speed`` of the line it decides on);
- the first kick-off (it waits for the clients to connect);
- a foul: rcssserver draws whether it sees one (``foul_detect_probability``). The replay sees every
  foul it could see (probability 1): every foul in the log must be one of those; the others are
  counted as ``unseen fouls``.

``python -m sim.reference.referee_check FILE...`` prints the counts.
"""

from __future__ import annotations

import argparse
from collections import Counter
from dataclasses import dataclass, field, replace

import numpy as np

from sim.match import NO_KICK, STOPPED, Match, MatchRules, PlayMode
from sim.reference.rcg import STATE_BITS
from sim.reference.record_match import load_match

M = PlayMode
_FOULS = {M.FOUL_CHARGE_L, M.FOUL_CHARGE_R}
_BY_TOUCH = {M.KICK_IN_L, M.KICK_IN_R, M.CORNER_KICK_L, M.CORNER_KICK_R, M.GOAL_KICK_L, M.GOAL_KICK_R, M.AFTER_GOAL_L}


@dataclass
class Report:
    shows: int = 0
    judged: int = 0  #: shows whose call was compared
    changes: Counter = field(default_factory=Counter)  #: mode changes the log has, compared, by mode
    agreed: Counter = field(default_factory=Counter)  #: of those, the ones the replay made too
    mismatches: list[str] = field(default_factory=list)
    open: int = 0  #: shows left out (see the module doc)
    unseen_fouls: int = 0
    ball_checked: int = 0

    def table(self) -> str:
        lines = [f"{self.shows} shows, {self.judged} judged, {self.open} open, {self.unseen_fouls} unseen fouls"]
        for mode in sorted(self.changes, key=lambda m: m.value):
            lines.append(f"  {mode.log_name:24s} {self.agreed[mode]}/{self.changes[mode]}")
        lines.append(f"  ball placements checked: {self.ball_checked}")
        lines.append(f"  mismatches: {len(self.mismatches)}")
        lines.extend("    " + text for text in self.mismatches[:20])
        return "\n".join(lines)


def _rules(meta: dict) -> MatchRules:
    sp = meta["server_param"]
    return MatchRules(
        half_time=int(float(sp["half_time"]) * 10),
        nr_normal_halfs=int(sp["nr_normal_halfs"]),
        extra_half_time=int(float(sp["extra_half_time"]) * 10),
        nr_extra_halfs=int(sp["nr_extra_halfs"]),
        golden_goal=sp["golden_goal"] == "1",
        use_offside=sp["use_offside"] == "1",
        kick_off_offside=sp["forbid_kick_off_offside"] == "1",
        free_kick_faults=sp["free_kick_faults"] == "1",
        back_passes=sp["back_passes"] == "1",
        proper_goal_kicks=sp["proper_goal_kicks"] == "1",
        drop_ball_time=int(sp["drop_ball_time"]),
        ball_stuck_area=float(sp["ball_stuck_area"]),
        max_goal_kicks=int(sp["max_goal_kicks"]),
        stopped_ball_vel=float(sp["stopped_ball_vel"]),
        goalie_max_moves=int(sp["goalie_max_moves"]),
        offside_active_area_size=float(sp["offside_active_area_size"]),
        offside_kick_margin=float(sp["offside_kick_margin"]),
        corner_kick_margin=float(sp["ckick_margin"]),
        kick_off_wait=int(sp["kick_off_wait"]),
        foul_detect_probability=1.0,
    )


def _bit(state, name: str) -> np.ndarray:
    return (state & STATE_BITS[name]) != 0


class _Replay:
    def __init__(self, path):
        self.rec = load_match(path)
        self.names = self.rec.playmode_names
        self.match = Match(11, 11, _rules(self.rec.meta), deterministic=True)
        self.ball_rand = float(self.rec.meta["server_param"]["ball_rand"])
        time = self.rec.time
        self.stoppage = np.zeros(len(time), dtype=np.int64)
        for row in range(1, len(time)):
            self.stoppage[row] = self.stoppage[row - 1] + 1 if time[row] == time[row - 1] else 0
        self.dash_column = self.rec.count_names.index("dash")
        self.tolerance = 2e-3
        self.contested = False  #: whether both sides touched the ball in the last cycle anyone did

    def sent(self, command: str, row: int) -> np.ndarray:
        """Which players' ``command`` the server executed in the cycle of show ``row``."""
        column = self.rec.count_names.index(command)
        return self.rec.counts[row, :, column] > self.rec.counts[row - 1, :, column]

    def mode(self, row: int) -> PlayMode:
        return PlayMode.from_log(self.names[self.rec.playmode[row]])

    def put(self, row: int, ball=None) -> None:
        rec, world = self.rec, self.match.world
        world.position[0] = rec.ball[row, :2] if ball is None else ball
        world.velocity[0] = rec.ball[row, 2:]
        world.position[1:] = rec.players[row, :, :2]
        world.velocity[1:] = rec.players[row, :, 2:4]
        world.body_angle[:] = rec.players[row, :, 4]

    def sync(self, row: int) -> None:
        match = self.match
        mode = self.mode(row)
        if match.mode != mode:
            match.change_mode(mode)
        match.score = [int(v) for v in self.rec.score[row]]
        match.time, match.stoppage = int(self.rec.time[row]), int(self.stoppage[row])
        self.put(row)

    def run(self) -> Report:
        rec, match = self.rec, self.match
        report = Report(shows=len(rec.time))
        self.sync(0)
        for row in range(1, len(rec.time)):
            before, after = self.mode(row - 1), self.mode(row)
            state = rec.state[row]
            if rec.time[row] > rec.time[row - 1] + 1:
                # rcssserver logs no show before a kick-off: the half's end, the wait, the kick-off
                match.time, match.stoppage = int(rec.time[row - 1]) + 1, 0
                match.analyse()
                match._auto_kick_off()
                for _ in range(match.rules.kick_off_wait):
                    if match.mode != M.BEFORE_KICK_OFF:
                        break
                    match._auto_kick_off()
                report.judged += 1
                self._compare(row, before, after, report)
                self.sync(row)
                continue
            # checkAutoMode after the last show
            match._auto_kick_off()
            # the commands of this cycle, at the last show's places
            dashed = rec.counts[row, :, self.dash_column] > rec.counts[row - 1, :, self.dash_column]
            match.dash_count += dashed
            match.last_dash[dashed] = rec.time[row]
            mode = match.mode
            # a command of this cycle: its counter went up (a tackle's bit stays on while it lasts)
            sent = {name: self.sent(name, row) for name in ("kick", "tackle", "catch")}
            kicked = sent["kick"] & _bit(state, "kick") & ~_bit(state, "kick_fault")
            tackled = sent["tackle"] & _bit(state, "tackle") & ~_bit(state, "tackle_fault")
            caught = sent["catch"] & _bit(state, "catch") & ~_bit(state, "catch_fault")
            for seat in np.flatnonzero(kicked):
                match.kick_taken(int(seat))
            if mode not in NO_KICK:
                for seat in np.flatnonzero(sent["kick"] & _bit(state, "kick_fault")):
                    match.failed_kick_taken(int(seat))
                # an intentional foul charges the opponents on the ball (their foul_charged bit)
                # rcssserver's draw of whether the referee sees a foul is the log's: seen where it
                # called one (the replay must then find the foul), unseen elsewhere
                charged = _bit(state, "foul_charged")
                seen = after in _FOULS and before not in _FOULS
                match.rules = replace(match.rules, foul_detect_probability=1.0 if seen else 0.0)
                for seat in np.flatnonzero(tackled):
                    foul = bool(np.any(charged & (match.sides != match.sides[seat])))
                    report.unseen_fouls += foul and not seen
                    match.tackle_taken(int(seat), foul)
            for seat in np.flatnonzero(caught):
                match.ball_caught(int(seat))
            # the movement: the show's places, the ball's own where the referee moved it after the
            # movement (a call at a command, such as a foul or an offside, put it there before)
            placed = after != before and match.mode == mode
            ball = None
            if placed:
                if kicked.any() or tackled.any():
                    report.open += 1
                    self.sync(row)
                    continue
                ball = rec.ball[row - 1, :2] + rec.ball[row - 1, 2:]
            self.put(row, ball)
            self.tolerance = 2e-3 if ball is None else self._slack(row - 1)
            if ball is not None and self._noise_decides(ball, row - 1):
                report.open += 1
                self.sync(row)
                continue
            collided = _bit(state, "ball_collide")
            for seat in np.flatnonzero(collided):
                match.ball_touched(int(seat))
            touching = kicked | tackled | caught | collided
            if touching.any():  # the log does not say in which order two sides' touches came
                self.contested = len(set(match.sides[touching].tolist())) > 1
            # the clock as rcssserver has it while the referees judge (Stadium::step)
            now = match.mode
            if now == M.BEFORE_KICK_OFF or now in STOPPED:
                match.time, match.stoppage = int(rec.time[row - 1]), int(self.stoppage[row - 1]) + 1
            elif now != M.TIME_OVER:
                match.time, match.stoppage = int(rec.time[row - 1]) + 1, 0
            if now != M.TIME_OVER:
                match.analyse()
            report.judged += 1
            self._compare(row, before, after, report)
            self.sync(row)
        return report

    def _slack(self, row: int) -> float:
        """How far rcssserver's ball noise can move the ball in the cycle after show ``row``."""
        return self.ball_rand * float(np.hypot(*self.rec.ball[row, 2:])) * 1.5 + 2.0e-3

    def _noise_decides(self, ball, row: int) -> bool:
        """Whether rcssserver's ball noise could have put the ball on the other side of a line, or
        its path on the other side of a goal post (tried at the corners of the noise's square)."""
        slack = self._slack(row)
        bs = self.match.params.ball_size
        x, y = abs(float(ball[0])), abs(float(ball[1]))
        lines_x, lines_y = (52.5 + bs, 52.5 - bs), (34.0 + bs,)
        if any(abs(x - line) < slack for line in lines_x) or any(abs(y - line) < slack for line in lines_y):
            return True
        if x <= 52.5 + bs:
            return False
        mouth = self.match.params.goal_width / 2 + self.match.params.goal_post_radius
        (x0, y0), line = self.rec.ball[row, :2].astype(np.float64), 52.5 + bs
        inside = set()
        for dx in (-slack, slack):
            for dy in (-slack, slack):
                bx, by = float(ball[0]) + dx, float(ball[1]) + dy
                if bx == x0:
                    continue
                crossing = y0 + (by - y0) / (bx - x0) * (np.sign(bx) * line - x0)
                inside.add(abs(crossing) <= mouth)
        return len(inside) > 1

    def _compare(self, row: int, before: PlayMode, after: PlayMode, report: Report) -> None:
        match, rec = self.match, self.rec
        got = match.mode
        if after != before:
            report.changes[after] += 1
        if got in _FOULS and before not in _FOULS and after not in _FOULS:
            report.unseen_fouls += 1  # a foul the replay sees at probability 1, rcssserver did not draw
            return
        if got != after and self.contested and {got, after} <= _BY_TOUCH:
            report.judged -= 1  # decided by which side touched last, in a cycle both sides did
            report.open += 1
            return
        if got != after:
            report.mismatches.append(
                f"row {row} t={rec.time[row]}: log {before.log_name}->{after.log_name}, replay {got.log_name}"
            )
            return
        if after != before:
            report.agreed[after] += 1
        if list(match.score) != [int(v) for v in rec.score[row]]:
            report.mismatches.append(f"row {row}: score {match.score}, log {rec.score[row].tolist()}")
        if after != before and match.world.velocity[0].tolist() == [0.0, 0.0] and match.ball_catcher is None:
            report.ball_checked += 1
            if not np.allclose(match.ball, rec.ball[row, :2], atol=self.tolerance):
                report.mismatches.append(
                    f"row {row} {after.log_name}: ball at {np.round(match.ball, 3).tolist()}, "
                    f"log {np.round(rec.ball[row, :2], 3).tolist()}"
                )


def check(path) -> Report:
    """Replay one golden match file's calls through Touchline's referees."""
    return _Replay(path).run()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m sim.reference.referee_check", description=__doc__.split("\n")[0])
    parser.add_argument("files", nargs="+")
    args = parser.parse_args(argv)
    failed = 0
    for path in args.files:
        report = check(path)
        print(path)
        print(report.table())
        failed += bool(report.mismatches)
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
