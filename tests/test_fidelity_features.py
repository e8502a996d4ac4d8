"""Touchline's low-level feature vector against HFO's own (``getState()``), recorded from the real HFO
with ``--fullstate`` (tests/golden/features/lowlevel_*.npz, ``python -m sim.reference.record_features``;
no HFO needed here): a 1v1 and a 2v2, every agent seat of each (offense agents and Touchline's goalie
as the defense's goalie agent; the 2v2's second defender is agent2d's npc). Each recorded state is
set into Touchline's world from the server's game log and Touchline's vector for that seat must equal
HFO's within 1e-3 on every index, except where the log cannot give what HFO's agent knew (listed
below, each with its reason, and asserted so that the list cannot grow unnoticed). docs/FIDELITY.md,
Features, has the rules."""

from __future__ import annotations

import json

import numpy as np
import pytest

from sim import features as F
from sim.actions import NOOP, Dash, Kick, Turn
from sim.hfo import HFOConfig, HFOGame
from sim.params import ServerParams
from sim.reference.rcg import STATE_BITS
from sim.reference.record_features import RECORDINGS, load, seat_vectors, self_mismatch, set_show, touchline_game
from tests.scenarios import place, scenario

TOLERANCE = 1e-3
PARAMS = ServerParams()
KICKABLE_AREA = PARAMS.player_size + PARAMS.ball_size + PARAMS.kickable_margin
#: the game log rounds velocities to 0.0001, so the direction of a velocity is known to within
#: 0.00007 / speed radians: below this speed a velocity angle cannot be compared (HFO's agent had the
#: server's exact velocity; a player slowing to rest keeps its direction while the log's goes to 0)
SLOW = 0.1


class Seat:
    """One agent seat of one recording: HFO's vectors and Touchline's for the same shows."""

    def __init__(self, name: str, seat: int):
        self.name, self.seat = name, seat
        self.data = data = load(name)
        self.recording = recording = RECORDINGS[name]
        self.game = touchline_game(recording.offense, recording.defense)
        self.meta = json.loads(str(data["meta"]))
        self.hfo = data[f"features_{seat}"].astype(np.float64)
        self.rows = data[f"rows_{seat}"]
        self.actions = data[f"actions_{seat}"].astype(np.float64)
        self.trials = data[f"trials_{seat}"]
        self.offense = seat < recording.offense
        mates = (recording.offense if self.offense else recording.defense) - 1
        opponents = recording.defense if self.offense else recording.offense
        self.layout = F.LowLevelLayout(teammates=mates, opponents=opponents)
        self.trial_starts = {start for _, start, _, _ in self.meta["episodes"]}
        self.touchline = self._touchline(recording)
        self.exclusions = self._excluded()

    def show(self, row: int) -> tuple[np.ndarray, np.ndarray]:
        return self.data["ball"][row], self.data["players"][row]

    def _touchline(self, recording) -> np.ndarray:
        """Touchline's vector for every recorded state. The show's collision bit is the server's
        ball collision of that cycle; the last-action flag comes from Touchline's own engine executing
        the action recorded in the state before (a trial's first state follows HFO's API's NOOPs after
        the previous trial, the run's first state its connection, which HFO reports as done)."""
        game = self.game
        n = recording.offense + recording.defense
        out = []
        for k, row in enumerate(self.rows):
            if k == 0:
                done = True
            elif self.trials[k] != self.trials[k - 1]:
                done = False
            else:
                set_show(game, *self.show(self.rows[k - 1]))
                actions = np.array([NOOP] * n, dtype=np.float64)
                actions[self.seat] = self.actions[k - 1]
                game.world.step(game.world.server_commands(actions), None)
                done = bool(game.world.last_action_ok[self.seat])
            ball, players = self.show(row)
            set_show(game, ball, players)
            # (a trial's first show has the bits of the cycle before HFO's placement)
            placed = int(self.data["cycles"][row]) in self.trial_starts
            game.world.collided_with_ball = [
                p for p in range(n) if int(players[p, 7]) & STATE_BITS["ball_collide"] and not placed
            ]
            game.world.last_action_ok[self.seat] = done
            out.append(game.perception.low_level(game.world)[self.seat].copy())
        return np.stack(out)

    # -- what cannot be compared ------------------------------------------------------------------
    def slow_angles(self) -> dict[tuple[int, int], np.ndarray]:
        """(sin, cos) indices of each velocity direction, and the states where that velocity is
        slower than SLOW (from HFO's own speed feature)."""

        def slow(index, speed_range):
            return F.denormalize(self.hfo[:, index], *speed_range) < SLOW

        out = {
            (F.SELF_VELOCITY_ANGLE_SIN, F.SELF_VELOCITY_ANGLE_COS): slow(F.SELF_SPEED, F.SELF_SPEED_RANGE),
            (F.BALL_VELOCITY_SIN, F.BALL_VELOCITY_COS): slow(F.BALL_SPEED, F.BALL_SPEED_RANGE),
        }
        for k in range(self.layout.teammates + self.layout.opponents):
            base = F.FIXED_SIZE + F.PLAYER_FEATURES * k
            out[(base + F.PLAYER_VELOCITY_SIN, base + F.PLAYER_VELOCITY_COS)] = slow(
                base + F.PLAYER_SPEED, F.PLAYER_SPEED_RANGE
            )
        return out

    def in_kickable_buffer(self) -> np.ndarray:
        """States with the ball inside librcsc's 0.055 m buffer at the kickable area's edge: there
        ``SelfObject::updateKickableState`` may still call the ball kickable from its interception
        estimates (the cycles each player needs to reach the ball), which Touchline does not make."""
        ball, players = self.data["ball"][self.rows], self.data["players"][self.rows, self.seat]
        distance = np.hypot(*(ball[:, 0:2] - players[:, 0:2]).T)
        return (distance > KICKABLE_AREA - F.KICKABLE_BUFFER) & (distance < KICKABLE_AREA - 0.001)

    def ball_of_the_cycle_before(self) -> np.ndarray:
        """States where HFO's agent had the ball where the show of the cycle before has it (its
        vector matches Touchline's for that show on the ball's position, not the show's own): the
        agent missed that cycle's sensor message and kept the old ball."""
        game = self.game
        out = np.zeros(len(self.rows), dtype=bool)
        ball = [F.BALL_ANGLE_SIN, F.BALL_ANGLE_COS, F.BALL_PROXIMITY]
        for k, row in enumerate(self.rows):
            if np.abs(self.touchline[k, ball] - self.hfo[k, ball]).max() <= TOLERANCE or row == 0:
                continue
            previous_ball, _ = self.show(row - 1)
            _, players = self.show(row)
            set_show(game, previous_ball, players)
            before = game.perception.low_level(game.world)[self.seat]
            out[k] = np.abs(before[ball] - self.hfo[k, ball]).max() <= TOLERANCE
        return out

    def _excluded(self) -> dict[str, tuple[tuple[int, ...], np.ndarray]]:
        """Each exclusion: the indices it covers and the states it holds for."""
        everything = tuple(range(F.BALL_POSITION_VALID, self.layout.size - 1))
        return {
            "kickable buffer": ((F.KICKABLE,), self.in_kickable_buffer()),
            "ball of the cycle before": (everything, self.ball_of_the_cycle_before()),
        }

    def compared(self) -> np.ndarray:
        """Which (state, index) pairs are held to HFO's value."""
        mask = np.ones(self.hfo.shape, dtype=bool)
        for indices, slow in self.slow_angles().items():
            for index in indices:
                mask[slow, index] = False
        for indices, states in self.exclusions.values():
            for index in indices:
                mask[states, index] = False
        return mask


SEATS = [
    (name, seat)
    for name, recording in RECORDINGS.items()
    if recording.fullstate
    for seat in (0, 1, 2)
    if f"features_{seat}" in load(name)
]
_CACHE: dict[tuple[str, int], Seat] = {}


def recorded(name: str, seat: int) -> Seat:
    if (name, seat) not in _CACHE:
        _CACHE[(name, seat)] = Seat(name, seat)
    return _CACHE[(name, seat)]


def test_the_recordings_hold_offense_and_defense_seats_with_fullstate():
    assert {(name, RECORDINGS[name].offense, RECORDINGS[name].defense) for name, _ in SEATS} == {
        ("1v1", 1, 1),
        ("2v2", 2, 2),
    }
    assert any(not recorded(*s).offense for s in SEATS) and any(recorded(*s).offense for s in SEATS)
    for name, seat in SEATS:
        s = recorded(name, seat)
        assert "--fullstate" in s.meta["options"]
        assert s.hfo.shape == (len(s.rows), s.layout.size) and len(s.rows) > 250
        assert len(set(s.trials)) >= 4
        assert (s.hfo[:, s.layout.last_action_success] < 0).sum() > 3
    # every kind of state the rules are about occurs in them
    chaser = recorded("1v1", 0)
    assert (chaser.hfo[:, F.KICKABLE] > 0).sum() > 10
    assert (chaser.hfo[:, chaser.layout.last_action_success] < 0).sum() > 50
    assert (np.abs(chaser.hfo[:, F.SELF_VELOCITY_ANGLE_SIN]) > 0.5).sum() > 20
    two = recorded("2v2", 0)
    assert (two.hfo[:, two.layout.teammate_unum(0)] > 0).sum() > 100  # a teammate is listed
    assert (two.hfo[:, two.layout.opponent_unum(1)] > 0).sum() > 100  # and both opponents


@pytest.mark.parametrize("name,seat", SEATS, ids=lambda v: str(v))
def test_each_state_describes_the_cycle_counted_from_its_trials_start(name, seat):
    """The alignment (``state_cycles``): every state's self features are those of the show it names."""
    s = recorded(name, seat)
    assert len(s.rows) == s.meta["seats"][str(seat)]["states"]  # every state kept
    game = touchline_game(RECORDINGS[name].offense, RECORDINGS[name].defense)
    shows = seat_vectors(game, s.data["ball"][s.rows], s.data["players"][s.rows], seat)
    assert self_mismatch(shows, s.hfo).max() < TOLERANCE


@pytest.mark.parametrize("name,seat", SEATS, ids=lambda v: str(v))
def test_touchlines_low_level_vector_is_hfos_on_every_index(name, seat):
    s = recorded(name, seat)
    mask = s.compared()
    error = np.where(mask, np.abs(s.touchline - s.hfo), 0.0)
    bad = np.argwhere(error > TOLERANCE)
    names = s.layout.names()
    report = [
        f"state {r} (cycle {s.data['cycles'][s.rows[r]]}) {i} {names[i]}: "
        f"HFO {s.hfo[r, i]:.4f}, Touchline {s.touchline[r, i]:.4f}"
        for r, i in bad[:20]
    ]
    assert len(bad) == 0, "\n".join(report)


@pytest.mark.parametrize("name,seat", SEATS, ids=lambda v: str(v))
def test_the_excluded_comparisons_are_the_listed_ones_and_few(name, seat):
    s = recorded(name, seat)
    mask = s.compared()
    # velocity directions are held wherever the log has them
    assert mask[:, F.SELF_VELOCITY_ANGLE_SIN].mean() > 0.1  # a goalie stands still most of the time
    assert mask[:, F.BALL_VELOCITY_SIN].mean() > 0.3
    # the exclusions for what the log cannot tell stay small
    excluded = s.exclusions
    assert excluded["kickable buffer"][1].sum() <= 10
    assert excluded["ball of the cycle before"][1].sum() <= 2
    # every other index is compared in every state but those
    slow = {index for pair in s.slow_angles() for index in pair}
    others = np.setdiff1d(np.arange(s.layout.size), sorted(slow | {F.KICKABLE}))
    rare = excluded["ball of the cycle before"][1]
    assert mask[~rare][:, others].all()


def test_the_opponents_control_of_the_ball_zeroes_its_velocity():
    """librcsc: when the opponent nearest the ball may kick it (its kickable area widened by the
    distance errors) and the player cannot, the ball's velocity is taken as zero."""
    game = scenario(offense=1, defense=1)
    place(game, ball=(40.0, 0.0), players=[(20.0, 0.0), (41.3, 0.0)])
    game.world.velocity[0] = (0.5, 0.0)
    game.perception.update(game.world)
    vector = _vector(game)
    assert vector[F.BALL_VELOCITY_VALID] == 1.0
    assert vector[F.BALL_SPEED] == -1.0 and vector[F.BALL_VELOCITY_COS] == 1.0
    place(game, ball=(40.0, 0.0), players=[(20.0, 0.0), (42.0, 0.0)])  # beyond the widened area
    game.world.velocity[0] = (0.5, 0.0)
    game.perception.update(game.world)
    assert _vector(game)[F.BALL_SPEED] == pytest.approx(2 * 0.5 / 5.0 - 1)


def test_players_carry_hfos_uniform_numbers():
    game = scenario(offense=2, defense=2)
    place(game, ball=(10.0, 0.0), players=[(5.0, 0.0), (6.0, 4.0), (40.0, 0.0), (30.0, 5.0)])
    layout = F.LowLevelLayout(teammates=1, opponents=2)
    first, second = game.perception.low_level(game.world)[0:2]
    assert first[layout.teammate_unum(0)] == pytest.approx(0.11)  # offense seats wear 7 and 11
    assert second[layout.teammate_unum(0)] == pytest.approx(0.07)
    assert sorted(first[[layout.opponent_unum(0), layout.opponent_unum(1)]]) == pytest.approx([0.01, 0.02])


# -- the rules one by one, in scenarios the 1v1 recording cannot hold ------------------------------
def _vector(game, seat: int = 0) -> np.ndarray:
    return game.perception.low_level(game.world)[seat]


def test_index_2_is_the_sine_of_body_minus_velocity_direction():
    game = scenario(offense=1)
    place(game, ball=(30.0, 0.0), players=[(20.0, 0.0)], angles=[0.0])
    game.world.velocity[1] = (0.0, 0.3)  # moving towards +y (90 degrees), facing 0
    game.perception.update(game.world)
    vector = _vector(game)
    assert vector[F.SELF_VELOCITY_ANGLE_SIN] == pytest.approx(-1.0)  # sin(0 - 90)
    assert vector[F.SELF_VELOCITY_ANGLE_COS] == pytest.approx(0.0, abs=1e-9)


def test_only_players_at_positive_x_of_the_agents_own_frame_are_listed():
    game = scenario(offense=2, defense=1)
    layout = F.LowLevelLayout(teammates=1, opponents=1)
    place(game, ball=(10.0, 0.0), players=[(5.0, 0.0), (-3.0, 4.0), (40.0, 0.0)])
    vector = _vector(game)
    assert vector[layout.teammate_unum(0)] == -1.0  # the teammate behind the half line is left out
    assert not vector[layout.teammate(0) : layout.teammate(0) + F.PLAYER_FEATURES].any()
    assert vector[layout.opponent_unum(0)] == pytest.approx(0.01)
    place(game, ball=(10.0, 0.0), players=[(5.0, 0.0), (3.0, 4.0), (40.0, 0.0)])
    assert _vector(game)[layout.teammate_unum(0)] == pytest.approx(0.11)  # HFO's number 11


def test_the_last_action_flag_says_whether_the_command_was_sent():
    game = scenario(offense=1)
    place(game, ball=(30.0, 0.0), players=[(20.0, 0.0)])
    flag = F.LowLevelLayout(0, 0).last_action_success
    assert game.step([Dash(50.0, 0.0)]).observations[0][flag] == 1.0
    assert game.step([NOOP]).observations[0][flag] == -1.0
    assert game.step([Kick(50.0, 0.0)]).observations[0][flag] == -1.0  # out of reach: librcsc sends nothing
    assert game.step([Turn(10.0)]).observations[0][flag] == 1.0


def test_kickable_keeps_librcscs_buffer_inside_the_kickable_area():
    game = scenario(offense=1)
    for gap, kickable in ((KICKABLE_AREA - F.KICKABLE_BUFFER - 0.01, 1.0), (KICKABLE_AREA - 0.02, -1.0)):
        place(game, ball=(20.0 + gap, 0.0), players=[(20.0, 0.0)])
        assert _vector(game)[F.KICKABLE] == kickable


def test_colliding_with_the_ball_is_the_servers_collision_not_a_distance():
    game = scenario(offense=1)
    place(game, ball=(20.0 + PARAMS.player_size + PARAMS.ball_size + 0.01, 0.0), players=[(20.0, 0.0)])
    assert _vector(game)[F.COLLIDING_BALL] == -1.0  # touching distance, no collision this cycle
    place(game, ball=(20.8, 0.0), players=[(20.0, 0.0)], angles=[0.0])
    observation = game.step([Dash(100.0, 0.0)]).observations[0]  # runs into the ball
    assert game.world.collided_with_ball == [0]
    assert observation[F.COLLIDING_BALL] == 1.0


# -- with noise: the distribution of every index over the recorded states ---------------------------
#: the indices whose distribution differs between HFO's vectors and Touchline's for the same states,
#: by reason (docs/FIDELITY.md, "The noisy setting"); asserted, so the list cannot grow unnoticed
NOISY_DEPARTURES = {
    "the goalie's velocity direction (body - velocity): a near-still goalie's velocity is the game "
    "log's, rounded to 0.0001 m/cycle, so its direction in the replayed state is not the server's "
    "(the recording's limit, not the sight's)": {2, 3},
    "the teacher's opponent (the goalie): librcsc matches each sight, named or not, to a player it "
    "remembers (WorldModel::localizePlayers, checkTeamPlayer), where Touchline keeps the named sights "
    "alone, so HFO's teacher lists the goalie in 81% of the states, Touchline's in 71%": set(range(58, 67)),
}


def noisy_replay(name: str, seat: int) -> tuple[np.ndarray, np.ndarray]:
    """HFO's noisy vectors of ``seat`` and Touchline's for the same states: the recorded shows
    played through Touchline's perception in order, each trial from its placement, so that
    Touchline's memory, neck and view evolve as its agents' would along HFO's trajectory."""
    data, recording = load(name), RECORDINGS[name]
    meta = json.loads(str(data["meta"]))
    game = HFOGame(HFOConfig(offense=recording.offense, defense=recording.defense, deterministic=True))
    game.reset(0)
    world, perception = game.world, game.perception
    vectors = {}
    for number, start, end, _ in meta["episodes"]:
        for cycle in range(start, end):
            rows = np.flatnonzero(data["cycles"] == cycle)
            if not len(rows):
                continue
            ball, players = (a.astype(np.float64) for a in (data["ball"][rows[-1]], data["players"][rows[-1]]))
            world.set_state(ball[0:2], ball[2:4], players[:, 0:2], players[:, 4], players[:, 2:4])
            world.stamina[:] = players[:, 6]
            if cycle == start:
                perception.reset(1000 + number)
            perception.update(world)
            vectors[rows[-1]] = perception.low_level(world)[seat].copy()
    rows = data[f"rows_{seat}"]
    keep = [k for k, row in enumerate(rows) if row in vectors]
    # HFO's vectors are float32 (``getState()``), computed in its own order: both are compared to
    # 1e-5, so that values both give exactly (a speed quantised to 0.01, a whole-degree body) tie
    # instead of differing in their last bits
    hfo = data[f"features_{seat}"][keep].astype(np.float64)
    return np.round(hfo, 5), np.round(np.stack([vectors[rows[k]] for k in keep]), 5)


@pytest.mark.parametrize("seat", [0, 1], ids=["teacher", "goalie"])
def test_with_noise_each_index_is_distributed_as_in_hfo_but_the_documented_ones(seat):
    from scipy import stats

    assert not RECORDINGS["1v1_noisy"].fullstate
    hfo, touchline = noisy_replay("1v1_noisy", seat)
    assert len(hfo) > 700
    layout = F.LowLevelLayout(teammates=0, opponents=1)
    departures = set().union(*NOISY_DEPARTURES.values())
    differ = []
    for index in range(layout.size - 1):  # the last-action flag follows the policy, not the sight
        if np.ptp(hfo[:, index]) == 0 and np.ptp(touchline[:, index]) == 0 and hfo[0, index] == touchline[0, index]:
            continue  # one and the same constant in both
        if stats.ks_2samp(hfo[:, index], touchline[:, index]).pvalue <= 0.01:
            differ.append(index)
    names = layout.names()
    unexplained = [f"{i} {names[i]}" for i in differ if i not in departures]
    assert not unexplained, unexplained
    # what the neck, the view and the memory decide agrees: whether the ball is known, its velocity
    assert F.BALL_POSITION_VALID not in differ and F.BALL_VELOCITY_VALID not in differ
