"""The match server on a shared zenoh network, attacked by a stranger who knows docs/PROTOCOL.md and
docs/DEPLOY.md: real server and agent processes, real zenoh sessions for the attackers.

- an eavesdropper that reads all traffic replays, alters and forges actions, observations, ends and
  errors: not one is played or accepted (the served trials equal the in-process ones bit for bit);
- joins never followed by a liveliness token hold no seat: reservations expire, a real agent joins
  while the squatter goes on;
- a lost join reply: the same request gets the same reply; a late or outrun reservation is told;
- floods of unsigned actions and huge joins get no answer and do not stall the match;
- docs/DEPLOY.md's access-control policy in a real router with two users: one reads and reaches
  nothing of the other's seat."""

from __future__ import annotations

import json
import re
import secrets
import threading
import time

import zenoh
from server_support import (
    ROOT,
    TOUCHLINE,
    Process,
    client_config,
    free_endpoint,
    open_session,
    query_json,
    start_agent,
    start_router,
    start_server,
    write_config,
)

import teachers
from agents.client import Client
from sim.hfo import HFOConfig, run_trials
from sim.server import PROTOCOL_VERSION, Keys
from sim.server.protocol import OBS, verify

KEYS = Keys("touchline", "match")


def _wait(predicate, timeout=20.0, what="condition"):
    end = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < end, f"timed out waiting for {what}"
        time.sleep(0.01)


def _status(session) -> dict:
    return query_json(session, KEYS.status)[1]


def _join(session, **fields) -> tuple[str, dict]:
    request = {"protocol": PROTOCOL_VERSION, "join_id": secrets.token_hex(8), **fields}
    return query_json(session, KEYS.join, json.dumps(request))


def _dropped(output: str) -> int:
    """Every ``dropped messages`` count of an agent's output (a team client's: of all its seats), summed."""
    found = re.findall(r"dropped messages: (\{.*?\})", output)
    return sum(sum(json.loads(counts.replace("'", '"')).values()) for counts in found)


def test_an_eavesdropper_who_reads_everything_cannot_act_or_feed_the_agents(tmp_path):
    hfo = {"trials": 6, "seed": 21, "frames_per_trial": 200}
    config = write_config(tmp_path / "serve.toml", hfo=hfo, serve={"deadline_ms": 30000})
    endpoint = free_endpoint()
    server = start_server(config, endpoint, "--results", str(tmp_path / "results.jsonl"))
    spy, attacker = open_session(endpoint), open_session(endpoint)
    handled: set[bytes] = set()  # the spy sees the attacker's own messages too: each message once
    sent = {"replayed actions": 0, "altered actions": 0, "unsigned actions": 0, "fake observations": 0}
    refused_joins = []

    def attack(sample: zenoh.Sample) -> None:
        key = str(sample.key_expr)
        payload = sample.payload.to_bytes()
        attachment = sample.attachment.to_bytes() if sample.attachment is not None else None
        if payload + (attachment or b"") in handled:
            return
        handled.add(payload + (attachment or b""))
        if key.endswith("/act") and attachment is not None:
            attacker.put(key, payload, attachment=attachment)  # the agent's own message again
            altered = re.sub(rb'"action": \[[^\]]*\]', b'"action": [3, 100.0, 180.0]', payload)
            attacker.put(key, altered, attachment=attachment)  # another action under the agent's signature
            attacker.put(key, altered)  # unsigned
            sent["replayed actions"] += 1
            sent["altered actions"] += 1
            sent["unsigned actions"] += 1
        elif key.endswith("/obs") and ((attachment or b"")[32:] + payload).startswith(b'{"type":"obs"'):
            # a raw "f64" observation's JSON head rides in the attachment, after the MAC
            attacker.put(key, payload, attachment=attachment)  # a replay: a valid signature, an old seq
            if attachment is not None and len(attachment) > 32:
                head = re.sub(rb'"seq":\d+', b'"seq":999999999', attachment[32:])
                attacker.put(key, payload, attachment=attachment[:32] + head)  # a newer seq under the old MAC
            else:
                fake = re.sub(rb'"seq":\d+', b'"seq":999999999', payload)
                attacker.put(key, fake, attachment=attachment)  # a newer seq under the old signature
            attacker.put(key, b'{"type": "end", "seq": 999999999, "reason": "match over", "trials": 0}')
            sent["fake observations"] += 3

    spying = spy.declare_subscriber(f"{KEYS.base}/**", attack)
    offense = start_agent(endpoint, "teachers:Teacher", "offense")
    goalie = start_agent(endpoint, "goalie", "defense", "--role", "goalie")
    try:
        offense.wait_for("joined seat 0")
        goalie.wait_for("joined seat 1")
        # with everything it read, the attacker can neither take a seat back nor a new one
        refused_joins.append(_join(attacker, seat=0, proof="0" * 64))
        refused_joins.append(_join(attacker, team="offense"))
        assert server.finish(120) == 0, server.output
        assert offense.finish(30) == 0 and goalie.finish(30) == 0, offense.output + goalie.output
    finally:
        spying.undeclare()
        spy.close()
        attacker.close()
        for process in (server, offense, goalie):
            process.kill()
    assert [reply["error"] for _, reply in refused_joins] == ["bad_proof", "no_seat"]
    assert min(sent.values()) > 100, sent
    # not one forged action played, not one fake observation acted on: the very trials of an
    # in-process run with the same seeds
    expected = run_trials(HFOConfig(**hfo), [teachers.make("teacher"), teachers.make("goalie")])
    served = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    assert served == [record.summary() for record in expected]
    refused = json.loads(re.search(r"refused messages: (\{.*\})", server.output).group(1))
    for seat in ("seat 0", "seat 1"):
        assert refused[seat]["unauthenticated"] > 100 and refused[seat]["replayed"] > 100, refused
        assert set(refused[seat]) <= {"unauthenticated", "replayed", "late"}, refused  # nothing was answered
    for agent in (offense, goalie):
        assert "late actions: 0" in agent.output and "match over" in agent.output
        assert _dropped(agent.output) > 100, agent.output


def test_an_eavesdropper_cannot_forge_or_replay_a_teams_bundle(tmp_path):
    """Two team clients, each team's seats in one bundle (one message a cycle each way), and an
    attacker who reads every bundle message: each action bundle again, altered under its MACs, and
    its first line alone under the second seat's MAC; each observation bundle again and with a newer
    seq under its MACs. Not one is played or accepted: the served trials are the in-process ones."""
    hfo = {"offense": 2, "defense": 2, "trials": 3, "seed": 8, "frames_per_trial": 150}
    layout = {"offense": ["remote", "remote"], "defense": ["remote", "remote"]}
    config = write_config(tmp_path / "serve.toml", hfo=hfo, serve={"deadline_ms": 30000}, **layout)
    endpoint = free_endpoint()
    server = start_server(config, endpoint, "--results", str(tmp_path / "results.jsonl"))
    spy, attacker = open_session(endpoint), open_session(endpoint)
    handled: set[bytes] = set()
    sent = {"actions": 0, "observations": 0}

    def attack(sample: zenoh.Sample) -> None:
        key, payload = str(sample.key_expr), sample.payload.to_bytes()
        attachment = sample.attachment.to_bytes() if sample.attachment is not None else b""
        if not attachment or payload + attachment in handled:
            return
        handled.add(payload + attachment)
        end = 1 + 32 * attachment[0]  # the MACs end, the header (or the seat list) begins
        if key.endswith("/act") and attachment[0] == 2:
            attacker.put(key, payload, attachment=attachment)  # the team's own message again
            altered = re.sub(rb'"action": \[[^\]]*\]', b'"action": [3, 100.0, 180.0]', payload)
            attacker.put(key, altered, attachment=attachment)  # other actions under the team's MACs
            first = attachment[end:].split(b",")[0]
            attacker.put(key, payload.split(b"\n")[0], attachment=bytes((1,)) + attachment[33:65] + first)
            attacker.put(key, payload, attachment=bytes((1,)) + b"m" * 32 + b"99")  # a seat of no bundle
            sent["actions"] += 4
        elif key.endswith("/obs") and attachment[end:].startswith(b'{"type":"obs"'):
            attacker.put(key, payload, attachment=attachment)  # a replay: valid MACs, an old seq
            newer = re.sub(rb'"seq":\d+', b'"seq":999999999', attachment[end:])
            attacker.put(key, payload, attachment=attachment[:end] + newer)  # a newer seq under the old MACs
            sent["observations"] += 2

    spying = spy.declare_subscriber(f"{KEYS.base}/team/**", attack)
    offense = start_agent(endpoint, "teacher", "offense", "--policy", "teacher")
    defense = start_agent(endpoint, "goalie", "defense", "--policy", "defender", "--role", "goalie")
    try:
        assert server.finish(180) == 0, server.output
        for team in (offense, defense):
            assert team.finish(30) == 0, team.output
    finally:
        spying.undeclare()
        spy.close()
        attacker.close()
        for process in (server, offense, defense):
            process.kill()
    assert min(sent.values()) > 100, sent
    policies = [teachers.make(name) for name in ("teacher", "teacher", "goalie", "defender")]
    expected = run_trials(HFOConfig(**hfo), policies)
    served = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    assert served == [record.summary() for record in expected]
    refused = json.loads(re.search(r"refused messages: (\{.*\})", server.output).group(1))
    unread = json.loads(re.search(r"refused bundle messages: (\{.*\})", server.output).group(1))
    assert unread["unauthenticated"] > 50, unread  # the messages for seat 99: nobody's, counted apart
    for seat in ("seat 0", "seat 1", "seat 2", "seat 3"):
        assert refused[seat]["unauthenticated"] > 50 and refused[seat]["replayed"] > 50, refused
        assert set(refused[seat]) <= {"unauthenticated", "replayed", "late"}, refused  # nothing was answered
    for team in (offense, defense):
        assert "in one bundle" in team.output and "late actions: 0" in team.output, team.output
        assert "match over" in team.output and _dropped(team.output) > 100, team.output


def test_squatted_seats_are_freed_in_time_and_a_real_agent_still_joins(tmp_path):
    config = write_config(
        tmp_path / "serve.toml", defense=["goalie"], hfo={"trials": 2, "seed": 3}, serve={"join_grace_s": 1.0}
    )
    endpoint = free_endpoint()
    server = start_server(config, endpoint)
    squatter = open_session(endpoint)
    agent = None
    stop = threading.Event()
    answers = []

    def squat() -> None:
        while not stop.is_set():
            try:
                answers.append(_join(squatter, team="offense")[1])
            except (AssertionError, ValueError):  # the server has gone (the match is over)
                return
            stop.wait(0.05)

    try:
        # joins that never declare their token: the seat is reserved, then free again within the grace
        for _ in range(5):
            _join(squatter, team="offense")
        assert _status(squatter)["seats"][0]["waiting_joins"] == 5
        time.sleep(1.0)
        _wait(lambda: _status(squatter)["seats"][0]["waiting_joins"] == 0, timeout=1.5, what="expiry")
        # a squatter that keeps joining: a real agent joins all the same and the match is played
        thread = threading.Thread(target=squat, daemon=True)
        thread.start()
        _wait(lambda: len(answers) > 5, what="the squatter")
        agent = start_agent(endpoint, "teacher", "offense")
        assert agent.finish(60) == 0, agent.output
        assert "joined seat 0" in agent.output and "match over; 2 trials here" in agent.output
        stop.set()
        thread.join(10)
        assert server.finish(30) == 0, server.output
    finally:
        stop.set()
        squatter.close()
        server.kill()
        if agent is not None:
            agent.kill()
    before = [a for a in answers if "error" not in a]
    assert before and all("key" in a for a in before)  # squatting joins got reservations, never no_seat first


def test_a_lost_join_reply_gets_the_same_reply_and_an_outrun_join_is_told(tmp_path):
    config = write_config(
        tmp_path / "serve.toml",
        defense=["goalie"],
        hfo={"trials": 100000, "seed": 3},
        serve={"join_grace_s": 1.5, "deadline_ms": 5000},
    )
    endpoint = free_endpoint()
    server = start_server(config, endpoint)
    session = open_session(endpoint)
    entities = []
    try:
        request = json.dumps({"protocol": PROTOCOL_VERSION, "join_id": "lost-reply-1", "team": "offense"})
        first, again = query_json(session, KEYS.join, request), query_json(session, KEYS.join, request)
        assert first[0] == "ok" and first == again  # a retry after a lost reply: the same seat, the same key
        other = query_json(session, KEYS.join, request.replace("lost-reply-1", "lost-reply-2"))[1]
        assert other["seat"] == 0 and other["key"] != first[1]["key"]  # a second reservation on the one seat
        ends = {}

        def listen(reply: dict) -> None:
            key = bytes.fromhex(reply["key"])

            def on_message(sample: zenoh.Sample) -> None:
                payload = sample.payload.to_bytes()
                attachment = sample.attachment.to_bytes() if sample.attachment is not None else None
                if verify(key, OBS, payload, attachment) is not None and b'"end"' in payload[:20]:
                    ends[reply["join_id"]] = json.loads(payload)

            entities.append(session.declare_subscriber(reply["keys"]["observation"], on_message))
            entities.append(session.liveliness().declare_token(reply["liveliness"]))

        listen(first[1])
        _wait(lambda: _status(session)["seats"][0]["connected"], what="the first reservation to hold the seat")
        kind, reused = query_json(session, KEYS.join, request)
        assert kind == "err" and reused["error"] == "join_id_reused"
        listen(other)  # the outrun reservation declares its token: it is told, signed with its own key
        _wait(lambda: "lost-reply-2" in ends, what="the void end")
        assert "join void" in ends["lost-reply-2"]["reason"] and "lost-reply-1" not in ends
        assert ends["lost-reply-2"]["presence"] == other["liveliness"].rsplit("/", 1)[1]
        server.popen.terminate()
        assert server.finish(20) == 0, server.output
    finally:
        for entity in reversed(entities):
            entity.undeclare()
        session.close()
        server.kill()


def test_a_late_agent_is_told_its_reservation_expired(tmp_path):
    config = write_config(tmp_path / "serve.toml", defense=["goalie"], hfo={"trials": 1}, serve={"join_grace_s": 0.5})
    endpoint = free_endpoint()
    server = start_server(config, endpoint)
    try:
        with Client([endpoint], team="offense") as client:
            client.join(check=lambda seat: time.sleep(1.5))  # declares its token after the grace
            assert client.play(teachers.make("teacher"), timeout=20) == []
            assert client.end_reason.startswith("join void")
        status = _status_of(endpoint)
        assert not status["seats"][0]["taken"]
    finally:
        server.kill()


def _status_of(endpoint: str) -> dict:
    session = open_session(endpoint)
    try:
        return _status(session)
    finally:
        session.close()


def test_floods_and_huge_joins_get_no_answer_and_do_not_stall_the_match(tmp_path):
    config = write_config(
        tmp_path / "serve.toml",
        hfo={"trials": 100000, "seed": 9, "frames_per_trial": 500},
        serve={"deadline_ms": 5000},
    )
    endpoint = free_endpoint()
    server = start_server(config, endpoint)
    offense = start_agent(endpoint, "teacher", "offense")
    goalie = start_agent(endpoint, "goalie", "defense", "--role", "goalie")
    observer, attacker = open_session(endpoint), open_session(endpoint)
    frames, errors = [], []
    entities = [
        observer.declare_subscriber(KEYS.monitor, lambda sample: frames.append(time.monotonic())),
        observer.declare_subscriber(f"{KEYS.base}/seat/*/error", lambda sample: errors.append(sample)),
    ]
    try:
        offense.wait_for("joined seat 0")
        goalie.wait_for("joined seat 1")
        _wait(lambda: len(frames) > 200, what="the match to run")
        quiet_start, quiet_frames = time.monotonic(), len(frames)
        time.sleep(1.0)
        quiet_rate = (len(frames) - quiet_frames) / (time.monotonic() - quiet_start)
        flood_start, flood_frames = time.monotonic(), len(frames)
        publisher = attacker.declare_publisher(KEYS.action(0), congestion_control=zenoh.CongestionControl.BLOCK)
        junk = json.dumps({"trial": 0, "cycle": 0, "action": [3, 100.0, 0.0]}).encode()
        for count in range(20_000):
            publisher.put(junk, attachment=b"x" * 32 if count % 2 else None)
        huge = json.dumps({"protocol": PROTOCOL_VERSION, "join_id": "huge-join-1", "name": "x" * 10_000_000})
        refusals = [query_json(attacker, KEYS.join, huge)[1]["error"] for _ in range(5)]
        flood_end = time.monotonic()
        flood_rate = (len(frames) - flood_frames) / (flood_end - flood_start)
        during = [t for t in frames if flood_start <= t <= flood_end]
        gaps = [b - a for a, b in zip(during, during[1:], strict=False)]
        status = _status(observer)
        print(f"victim cycles/s quiet {quiet_rate:.0f}, during the flood {flood_rate:.0f}")
        assert refusals == ["too_large"] * 5
        _wait(lambda: _status(observer)["seats"][0]["errors"].get("unauthenticated", 0) >= 20_000, timeout=30)
        status = _status(observer)
        assert [s["late"] for s in status["seats"]] == [0, 0]
        assert errors == []  # nothing was answered, to anyone
        assert during and max(gaps) < 1.0, f"the match stalled for {max(gaps):.3f} s"
        publisher.undeclare()
    finally:
        for entity in entities:
            entity.undeclare()
        observer.close()
        attacker.close()
        server.popen.terminate()
        server.finish(30)
        for process in (server, offense, goalie):
            process.kill()


ACL_BLOCK = next(
    block
    for block in re.findall(r"```json5\n(.*?)```", (ROOT / "docs" / "DEPLOY.md").read_text(), re.S)
    if "access_control" in block
)


def test_the_access_control_policy_of_the_deploy_page_in_a_real_router(tmp_path):
    users = tmp_path / "users.txt"
    users.write_text("server:server-pw\nteam-a:a-pw\nteam-b:b-pw\n")
    router_endpoint = free_endpoint()
    router_config = tmp_path / "router.json5"
    router_config.write_text(
        ACL_BLOCK.replace("tls/10.0.0.5:7447", router_endpoint).replace("/etc/touchline/users.txt", str(users))
    )
    router = start_router(router_config)
    configs = {
        user: client_config(tmp_path / f"{user}.json5", router_endpoint, user, password)
        for user, password in (("server", "server-pw"), ("team-a", "a-pw"), ("team-b", "b-pw"))
    }
    serve = write_config(tmp_path / "serve.toml", hfo={"trials": 3, "seed": 5, "frames_per_trial": 200})
    server = Process(
        TOUCHLINE
        + ["serve", "--config", str(serve), "--connect", router_endpoint, "--zenoh-config", str(configs["server"])]
    )
    server.wait_for("ready")
    # team-b's snooping session: the same user that plays seat 1
    # (two sessions: a session's own puts reach its own subscribers without the router)
    snoop = zenoh.open(zenoh.Config.from_file(str(configs["team-b"])))
    forger = zenoh.open(zenoh.Config.from_file(str(configs["team-b"])))
    seen = {"seat 0": 0, "seat 1": 0, "other": 0}

    def count(sample: zenoh.Sample) -> None:
        key = str(sample.key_expr)
        seen["seat 0" if "/seat/0/" in key else "seat 1" if "/seat/1/" in key else "other"] += 1

    entities = [
        snoop.declare_subscriber("touchline/**", count),
        snoop.declare_subscriber(KEYS.observation(0), count),
        snoop.declare_subscriber(KEYS.action(0), count),
        snoop.declare_subscriber(KEYS.error(0), count),
        snoop.declare_subscriber(KEYS.observation(1), count),
    ]
    a = start_agent(router_endpoint, "teacher", "offense", "--zenoh-config", str(configs["team-a"]))
    b = start_agent(router_endpoint, "goalie", "defense", "--zenoh-config", str(configs["team-b"]))
    try:
        a.wait_for("joined seat 0", timeout=60)
        b.wait_for("joined seat 1", timeout=60)
        for _ in range(200):  # team-b acting on seat 0's key: the router drops it
            forger.put(KEYS.action(0), b'{"trial": 0, "cycle": 0, "action": [3, 100.0, 0.0]}')
            forger.put(KEYS.observation(1), b'{"type": "end", "seq": 99999, "reason": "fake", "trials": 0}')
        assert server.finish(120) == 0, server.output
        assert a.finish(30) == 0 and b.finish(30) == 0, a.output + b.output
    finally:
        for entity in entities:
            entity.undeclare()
        snoop.close()
        forger.close()
        for process in (server, a, b, router):
            process.kill()
    assert seen["seat 0"] == 0, seen  # team-b read nothing of seat 0
    assert seen["seat 1"] > 100, seen  # and its own seat's messages came through
    refused = re.search(r"refused messages: (\{.*\})", server.output)
    assert refused is None or "seat 0" not in json.loads(refused.group(1)), server.output  # nothing reached it
    assert _dropped(b.output) == 0, b.output  # nor could team-b publish on its own observation key
    assert "late actions: 0" in a.output and "match over; 3 trials here" in a.output
