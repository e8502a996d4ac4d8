"""The rcssserver client team: its message parser and self-localization on handwritten messages, and
one short match against agent2d on the real rcssserver (skipped without HFO)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.actions import NOOP, Catch, Dash, Kick, Tackle, Turn
from sim.match import LEFT, RIGHT, PlayMode
from sim.match_game import Move
from sim.reference.locate import hfo_available
from sim.reference.rcss_team import (
    LANDMARKS,
    Belief,
    RcssTeam,
    command_text,
    localize,
    parse_hear,
    parse_see,
    parse_sense_body,
)

SEE = (
    "(see 120 ((f c) 10.5 -3 0 0) ((f c b) 36.2 70) ((g r) 60.3 5) ((f r t) 70.1 -25) "
    '((b) 10 -3 0.5 -1.2) ((p "base" 1 goalie) 55 2) ((p "touchline" 5) 12.2 30 0.1 -0.3 90 0) '
    '((p "base" 7) 3.3 -40 0 0 170 10 t) ((p "base") 40 -10) ((p) 70 15) ((l r) 60 -80) ((B) 1.2 170) ((F) 2 100))'
)
SENSE_BODY = (
    "(sense_body 120 (view_mode high normal) (stamina 7650.5 0.98 120000) (speed 0.42 -12) "
    "(head_angle 15) (kick 3) (dash 40) (turn 20) (say 0) (turn_neck 1) (catch 0) (move 1) (change_view 0) "
    "(arm (movable 0) (expires 0) (target 0 0) (count 0)) (focus (target none) (count 0)) "
    "(tackle (expires 0) (count 0)) (collision none) (foul (charged 0) (card none)))"
)


def test_a_see_message_gives_each_object_with_its_numbers():
    seen = parse_see(SEE)
    assert seen.time == 120
    names = [o.name for o in seen.objects]
    assert names[:4] == ["f c", "f c b", "g r", "f r t"]
    ball = seen.objects[4]
    assert (ball.kind, ball.distance, ball.direction, ball.dist_change, ball.dir_change) == ("b", 10, -3, 0.5, -1.2)
    goalie = seen.objects[5]
    assert (goalie.team, goalie.unum, goalie.goalie, goalie.distance, goalie.body) == ("base", 1, True, 55, None)
    mate = seen.objects[6]
    assert (mate.team, mate.unum, mate.body, mate.head, mate.dist_change) == ("touchline", 5, 90, 0, 0.1)
    tackling = seen.objects[7]
    assert (tackling.unum, tackling.body, tackling.head) == (7, 170, 10)  # the trailing "t" is not a number
    assert (seen.objects[8].team, seen.objects[8].unum) == ("base", None)
    assert (seen.objects[9].team, seen.objects[9].unum) == (None, None)
    assert [o.kind for o in seen.objects[10:]] == ["l", "B", "F"]


def test_malformed_messages_are_refused_or_skipped_not_raised():
    assert parse_see("(sense_body 3)") is None
    assert parse_see("garbage") is None
    assert parse_see("(see 5 ((f c) x y) ((b) 3 4").objects == []
    assert parse_sense_body("(see 1)") is None
    assert parse_sense_body("(sense_body 1 (stamina abc 1 1))") is None
    team = RcssTeam(None)
    team.beliefs = [Belief(1, True)]
    for text in ("(see 1 ((f q z) 3 4))", "(hear)", "(sense_body x)", "(see", "\x00", "(player_type (id 0))"):
        assert team.handle(0, text) is False
    assert team.handle(0, "(think)") is True


def test_sense_body_gives_stamina_speed_head_angle_and_view_mode():
    body = parse_sense_body(SENSE_BODY)
    assert (body.time, body.view_mode, body.stamina, body.effort) == (120, ("high", "normal"), 7650.5, 0.98)
    assert (body.speed, body.speed_dir, body.head_angle) == (0.42, -12, 15)


def test_the_referee_sets_the_play_mode_the_score_and_whose_set_play_it_is():
    assert parse_hear("(hear 0 referee kick_off_l)") == (0, "referee", "kick_off_l")
    assert parse_hear('(hear 12 30 our 4 "pass")') == (12, "30", 'our 4 "pass"')
    team = RcssTeam(None)
    team.beliefs = [Belief(1, True)]
    team.side = RIGHT
    team.handle(0, "(hear 50 referee goal_l_1)")
    assert team.mode == PlayMode.AFTER_GOAL_L and team.score == [1, 0]
    team.handle(0, "(hear 51 referee kick_off_r)")
    view = team.views()[0]
    assert view.mode == PlayMode.KICK_OFF_R and view.ours is True and view.score == (0, 1) and view.time == 51
    team.handle(0, "(hear 60 referee goalie_catch_ball_r)")
    team.handle(0, "(hear 60 referee free_kick_r)")
    assert team.views()[0].holding
    team.handle(0, "(hear 61 referee play_on)")
    assert not team.views()[0].holding and team.views()[0].ours is None
    team.handle(0, "(hear 62 referee yellow_card_l_3)")  # not a play mode: the mode stays
    assert team.mode == PlayMode.PLAY_ON


def _seen_flags(position, head, names):
    """What a player at ``position`` with its head at ``head`` degrees sees of ``names`` (exactly)."""
    out = []
    for name in names:
        offset = np.array(LANDMARKS[name]) - position
        direction = (math.degrees(math.atan2(offset[1], offset[0])) - head + 180.0) % 360.0 - 180.0
        out.append((name, float(np.hypot(*offset)), direction))
    return out


def test_localize_finds_the_position_and_head_from_two_or_more_flags():
    position, head = np.array([-20.0, 12.0]), 35.0
    seen = _seen_flags(position, head, ["f c", "f c b", "f b r 10", "f p r b", "g r"])
    fix = localize([(LANDMARKS[n], d, a) for n, d, a in seen])
    assert np.allclose(fix[0], position, atol=1e-6) and math.isclose(fix[1], head, abs_tol=1e-6)
    two = localize([(LANDMARKS[n], d, a) for n, d, a in seen[:2]])
    assert np.allclose(two[0], position, atol=1e-6) and math.isclose(two[1], head, abs_tol=1e-6)
    # rcssserver's quantised distances (0.1 steps on a log scale) and whole-degree directions
    rough = [(LANDMARKS[n], round(d * 1.02, 1), round(a)) for n, d, a in seen]
    fix = localize(rough)
    assert np.hypot(*(fix[0] - position)) < 1.5 and abs(fix[1] - head) < 2.0
    assert localize([(LANDMARKS["f c"], 10.0, 0.0)]) is None  # one flag and no head direction
    one = localize([(LANDMARKS["f c"], 10.0, 0.0)], head=180.0)
    assert np.allclose(one[0], [10.0, 0.0])


def test_a_player_places_itself_the_ball_and_the_others_in_its_team_frame():
    position, head = np.array([10.0, -5.0]), -60.0
    flags = _seen_flags(position, head, ["f c", "f r t", "f t r 20", "f p r t"])
    text = "(see 7 " + " ".join(f"(({n}) {d:.2f} {a:.2f})" for n, d, a in flags)
    text += ' ((b) 5 0 0 0) ((p "touchline" 3) 4 90) ((p "base" 9) 8 -30))'
    belief = Belief(2, False)
    belief.see(parse_see(text), "touchline", mirror=False)
    assert np.allclose(belief.position, position, atol=0.05) and abs(belief.body - head) < 0.5
    assert np.allclose(
        belief.ball, position + 5 * np.array([math.cos(math.radians(head)), math.sin(math.radians(head))]), atol=0.1
    )
    view = belief.view(1, LEFT, PlayMode.PLAY_ON, None, (0, 0), 7, False)
    assert view.teammate_ids.tolist() == [2] and view.opponent_ids.tolist() == [8]
    assert view.ball_age == 0 and not view.kickable
    # the right team: the server names the flags as the left team sees the pitch; turned round, its
    # own goal is at x = -52.5 too
    right = Belief(2, False)
    right.see(parse_see(text), "touchline", mirror=True)
    assert np.allclose(right.position, -position, atol=0.05) and abs(((right.body - head) % 360.0) - 180.0) < 0.5
    # the memory: the ball is carried on and forgotten after BALL_VALID cycles, players after memory_cycles
    assert belief.view(1, LEFT, PlayMode.PLAY_ON, None, (0, 0), 30, False).ball is None
    assert belief.view(1, LEFT, PlayMode.PLAY_ON, None, (0, 0), 40, False).teammates.shape == (0, 2)


def test_commands_are_written_as_rcssserver_reads_them():
    assert command_text(Dash(80, -45)) == "(dash 80.0000 -45.0000)"
    assert command_text(Turn(30)) == "(turn 30.0000)"
    assert command_text(Kick(100, 10)) == "(kick 100.0000 10.0000)"
    assert command_text(Tackle(5)) == "(tackle 5.0000)"
    assert command_text(Catch(-20)) == "(catch -20.0000)"
    assert command_text(Move(-10, 3.5)) == "(move -10.0000 3.5000)"
    assert command_text(NOOP) is None
    assert command_text(Move(float("nan"), 0)) is None
    assert command_text("nonsense") is None  # a broken command is dropped, as the match loop plays NOOP


@pytest.mark.hfo
@pytest.mark.skipif(not hfo_available(), reason="the real HFO is not here (set TOUCHLINE_HFO_DIR)")
def test_the_formation_team_plays_a_short_match_against_agent2d_on_rcssserver():
    from sim.reference.rcss_team import play_against_base
    from sim.reference.record_match import MatchOptions
    from teachers.teams import make_team

    result = play_against_base(None, make_team("formation"), MatchOptions(half_time=100, kick_off_wait=10), nice=0)
    assert result.cycles >= 200  # it answered every cycle of both halves
    assert result.sent > 500  # its players sent commands
    assert result.moved > 5.0  # and moved on the pitch (the game log's positions)
    assert min(result.score) >= 0
