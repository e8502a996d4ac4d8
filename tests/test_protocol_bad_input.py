"""Bad input on the wire: every signed case gets an error reply on the sender's error key that names
the problem, is counted by the server, and does not delay the other seat's play; unsigned or
forged messages are counted and never answered.

One server process, one goalie agent process (seat 1), seat 0 played by a client in this process
(its policy notes when it is asked to act), and a separate zenoh session that misbehaves."""

from __future__ import annotations

import json
import signal
import threading
import time

import pytest
from server_support import free_endpoint, open_session, query_json, start_agent, start_server, write_config

import teachers
from agents.client import Client
from sim.server import PROTOCOL_VERSION, Keys
from sim.server.protocol import ACT, sign

KEYS = Keys("touchline", "match")
DEADLINE_MS = 3000  # a seat that waited for a deadline would show a gap this long


class Timed(teachers.Teacher):
    """The teacher, noting the time of every decision."""

    def __init__(self):
        super().__init__()
        self.times: list[float] = []

    def act(self, observation):
        self.times.append(time.monotonic())
        return super().act(observation)


class Match:
    def __init__(self, tmp_path):
        config = write_config(
            tmp_path / "serve.toml", hfo={"trials": 100000, "seed": 1}, serve={"deadline_ms": DEADLINE_MS}
        )
        self.endpoint = free_endpoint()
        self.server = start_server(config, self.endpoint)
        self.goalie = start_agent(self.endpoint, "goalie", "defense")
        self.client = Client([self.endpoint], team="offense", name="timed")
        self.seat = self.client.join()
        self.policy = Timed()
        self.player = threading.Thread(target=self.client.play, args=(self.policy,), daemon=True)
        self.player.start()
        self.goalie.wait_for("joined seat 1")
        self.session = open_session(self.endpoint)
        self.errors: dict[int, list[dict]] = {0: [], 1: []}
        self.entities = [self.session.declare_subscriber(KEYS.error(seat), self._collector(seat)) for seat in (0, 1)]
        self.publishers = {seat: self.session.declare_publisher(KEYS.action(seat)) for seat in (0, 1)}
        self.entities += list(self.publishers.values())
        self.wait_for_play(10, timeout=60)  # a loaded machine may take a while for the first cycles

    def _collector(self, seat):
        return lambda sample: self.errors[seat].append(json.loads(sample.payload.to_bytes()))

    def wait_for_play(self, decisions: int, since: float | None = None, timeout: float = 20.0) -> None:
        end = time.monotonic() + timeout
        start = time.monotonic() if since is None else since
        while sum(1 for t in self.policy.times[-decisions - 5 :] if t >= start) < decisions:
            assert time.monotonic() < end, "the match stopped advancing"
            time.sleep(0.01)

    def send(self, payload, seat: int = 0, key: bytes | None = None) -> None:
        """Put ``payload`` on ``seat``'s action key, signed with ``key`` (default seat 0's, b"": unsigned)."""
        data = payload if isinstance(payload, bytes) else (payload if isinstance(payload, str) else json.dumps(payload))
        data = data.encode() if isinstance(data, str) else data
        key = self.seat.key if key is None else key
        self.publishers[seat].put(data, attachment=sign(key, ACT, data) if key else None)

    def action(self, **changes) -> dict:
        message = {"trial": 0, "cycle": 0, "action": [0, 50.0, 0.0]}
        message.update(changes)
        return message

    def expect(self, code: str, seat: int = 0, timeout: float = 10.0) -> dict:
        """The first error with ``code`` on ``seat``'s error key that came after ``mark``."""
        end = time.monotonic() + timeout
        while True:
            found = [e for e in self.errors[seat][self.mark[seat] :] if e["error"] == code]
            if found:
                return found[0]
            got = self.errors[seat][self.mark[seat] :]
            assert time.monotonic() < end, f"no {code!r} error on seat {seat}; got {got}"
            time.sleep(0.005)

    def late_counts(self) -> list[int]:
        return [s["late"] for s in query_json(self.session, KEYS.status)[1]["seats"]]

    def begin(self) -> float:
        self.mark = {seat: len(errors) for seat, errors in self.errors.items()}
        # a fresh agent process may miss an early deadline on a loaded machine (its first decision
        # compiles and imports); what a case must not do is make a seat late while it is handled
        self.late_before = self.late_counts()
        self.started = time.monotonic()
        return self.started

    def counted(self, code: str, seat: int) -> int:
        return query_json(self.session, KEYS.status)[1]["seats"][seat]["errors"].get(code, 0)

    def assert_not_delayed(self, code: str, seat: int = 0) -> None:
        """Play went on at its pace while the bad input was handled, and the server counted it."""
        self.wait_for_play(30, since=self.started)
        times = [t for t in self.policy.times if t >= self.started - 0.05]
        gaps = [b - a for a, b in zip(times, times[1:], strict=False)]
        assert max(gaps) < 0.5 * DEADLINE_MS / 1000, f"a cycle took {max(gaps):.3f} s"
        status = query_json(self.session, KEYS.status)[1]
        assert status["seats"][seat]["errors"].get(code, 0) >= 1
        assert [s["late"] for s in status["seats"]] == self.late_before
        assert self.goalie.popen.poll() is None and self.server.popen.poll() is None

    def close(self) -> None:
        for entity in self.entities:
            entity.undeclare()
        self.session.close()
        self.server.popen.send_signal(signal.SIGTERM)
        self.server.finish(30)
        self.player.join(10)
        self.client.close()
        self.goalie.finish(30)
        for process in (self.server, self.goalie):
            process.kill()


@pytest.fixture(scope="module")
def match(tmp_path_factory):
    match = Match(tmp_path_factory.mktemp("bad_input"))
    yield match
    match.close()
    assert "refused messages" in match.server.output  # the server's own summary counts them too


def test_garbage_bytes(match):
    match.begin()
    match.send(b"\xff\xfe\x00garbage\x80")
    assert "UTF-8" in match.expect("not_json")["detail"]
    match.begin()
    match.send(b'{"trial": 0, "cycle":')
    assert "not JSON" in match.expect("not_json")["detail"]
    match.assert_not_delayed("not_json")


def test_wrong_schema(match):
    match.begin()
    match.send([1, 2, 3])
    assert "JSON object" in match.expect("wrong_schema")["detail"]
    match.begin()
    message = match.action(colour="red")
    del message["cycle"]
    match.send(message)
    detail = match.expect("wrong_schema")["detail"]
    assert "'cycle'" in detail and "'colour'" in detail
    match.assert_not_delayed("wrong_schema")


def test_wrong_types(match):
    match.begin()
    match.send(match.action(cycle="7"))
    assert "'cycle' must be an integer" in match.expect("wrong_type")["detail"]
    match.begin()
    match.send(match.action(action=[0, "fast", 0]))
    assert "power must be a number" in match.expect("wrong_type")["detail"]
    match.assert_not_delayed("wrong_type")


def test_nan_and_infinite_parameters(match):
    match.begin()
    match.send(json.dumps(match.action()).replace("50.0", "NaN"))
    assert "NaN" in match.expect("not_finite")["detail"]
    match.begin()
    match.send(json.dumps(match.action()).replace("50.0", "1e999"))  # valid JSON, parses to infinity
    assert "power must be finite" in match.expect("not_finite")["detail"]
    match.assert_not_delayed("not_finite")


def test_unknown_action_type(match):
    match.begin()
    match.send(match.action(action=[9, 0.0, 0.0]))
    assert "unknown action type 9" in match.expect("unknown_action")["detail"]
    match.begin()
    match.send(match.action(action=["JUMP", 1.0]))
    assert "'JUMP'" in match.expect("unknown_action")["detail"]
    match.assert_not_delayed("unknown_action")


def test_huge_message(match):
    """Refused unread, so nobody can be told: counted only."""
    before = match.counted("too_large", 0)
    match.begin()
    match.send(json.dumps(match.action(padding="x" * 200_000)))
    end = time.monotonic() + 10
    while match.counted("too_large", 0) == before:
        assert time.monotonic() < end, "the large message was not counted"
        time.sleep(0.02)
    match.assert_not_delayed("too_large")
    assert not match.errors[0][match.mark[0] :]


def test_flood(match):
    """The holder's own flood of distinct signed messages: dropped unread after the limit and
    answered once a cycle (its own action of that cycle is among the dropped: a seat that floods
    itself may play NOOP)."""
    match.begin()
    for cycle in range(3000):
        match.send(match.action(trial=-5, cycle=cycle))
    assert "signed messages on this seat's action key in one cycle" in match.expect("flood")["detail"]
    match.wait_for_play(30, since=match.started)
    assert len(match.errors[0]) - match.mark[0] < 1500  # answers are rate limited


def test_copies_of_a_captured_message_are_dropped_and_delay_nobody(match):
    """Someone who captured one signed message of the seat (refused: it never was played) and sends
    it again and again: one decoding, one answer, and the seat's own action still gets through."""
    match.begin()
    captured = json.dumps(match.action(trial=-7))
    for _ in range(3000):
        match.send(captured)
    match.expect("past_cycle")
    match.assert_not_delayed("replayed")
    assert len([e for e in match.errors[0][match.mark[0] :] if e["error"] == "past_cycle"]) < 100


def test_unsigned_and_forged_messages_are_counted_never_answered(match):
    before = [match.counted("unauthenticated", seat) for seat in (0, 1)]
    match.begin()
    match.send(match.action(), key=b"")  # unsigned
    match.send(match.action(), key=b"k" * 32)  # signed with a key that is not the seat's
    match.send(match.action(), seat=1)  # seat 0's key on seat 1's action key
    end = time.monotonic() + 10
    while [match.counted("unauthenticated", seat) for seat in (0, 1)] != [before[0] + 2, before[1] + 1]:
        assert time.monotonic() < end, "the forged messages were not counted"
        time.sleep(0.02)
    match.assert_not_delayed("unauthenticated")
    assert not match.errors[0][match.mark[0] :] and not match.errors[1][match.mark[1] :]


def test_past_and_future_cycles(match):
    match.begin()
    match.send(match.action(trial=-1, cycle=0))
    assert "trial -1 cycle 0 refused" in match.expect("past_cycle")["detail"]
    match.begin()
    match.send(match.action(trial=10**9, cycle=5))
    assert "the server is at trial" in match.expect("future_cycle")["detail"]
    match.assert_not_delayed("future_cycle")


def test_join_refusals_name_the_problem(match):
    session = match.session
    kind, error = query_json(session, KEYS.join, json.dumps({"protocol": PROTOCOL_VERSION + 1, "team": "offense"}))
    assert kind == "err" and error["error"] == "protocol_version"
    assert f"speaks protocol {PROTOCOL_VERSION}" in error["detail"]
    # a protocol-1 client (tokens in clear) is told why, before anything else is looked at
    kind, error = query_json(session, KEYS.join, json.dumps({"protocol": 1, "team": "offense", "token": None}))
    assert kind == "err" and error["error"] == "protocol_version" and "update the client" in error["detail"]
    join = {"protocol": PROTOCOL_VERSION, "join_id": "test-join-0001"}
    kind, error = query_json(session, KEYS.join, json.dumps({**join, "team": "defense"}))
    assert kind == "err" and error["error"] == "no_seat" and "defense 1 (goalie) taken" in error["detail"]
    kind, error = query_json(session, KEYS.join, json.dumps({**join, "seat": 0, "proof": "1" * 64}))
    assert kind == "err" and error["error"] == "bad_proof"
    kind, error = query_json(session, KEYS.join, json.dumps({**join, "token": "1" * 32}))
    assert kind == "err" and error["error"] == "wrong_schema" and "'token'" in error["detail"]
    kind, error = query_json(session, KEYS.join, json.dumps({"protocol": PROTOCOL_VERSION}))
    assert kind == "err" and error["error"] == "wrong_schema" and "join_id" in error["detail"]
    kind, error = query_json(session, KEYS.join, json.dumps({**join, "name": "x" * 10_000}))
    assert kind == "err" and error["error"] == "too_large" and "4096" in error["detail"]
    kind, error = query_json(session, KEYS.join, b"\xff not json")
    assert kind == "err" and error["error"] == "not_json"
    match.begin()
    match.assert_not_delayed("not_json")
