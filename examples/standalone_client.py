#!/usr/bin/env python3
"""A Touchline agent that imports only zenoh and the standard library, written from docs/PROTOCOL.md.

It joins the offense, chases the ball, shoots at the goal and prints every trial's outcome:

    python examples/standalone_client.py --connect tcp/127.0.0.1:7450 --trials 1
"""

import argparse
import hashlib
import hmac
import json
import math
import queue
import secrets
import sys
import time

import zenoh

PROTOCOL = 2
# low-level feature indices (docs/PROTOCOL.md, "Observations")
KICKABLE, GOAL_SIN, GOAL_COS, BALL_VALID, BALL_SIN, BALL_COS = 12, 13, 14, 50, 51, 52
DASH, TURN, KICK = 0, 1, 3


def decide(obs):
    """[type, power, direction] from the observation (angles are (sin, cos) relative to the body)."""
    if obs[BALL_VALID] < 0:
        return [TURN, 0.0, 60.0]  # the ball is out of the view cone: look around
    if obs[KICKABLE] > 0:
        return [KICK, 100.0, math.degrees(math.atan2(obs[GOAL_SIN], obs[GOAL_COS]))]
    ball = math.degrees(math.atan2(obs[BALL_SIN], obs[BALL_COS]))
    return [TURN, 0.0, ball] if abs(ball) > 15 else [DASH, 100.0, 0.0]


def signed(key, label, payload, attachment):
    """The message's header (b"" if none) when its attachment starts with HMAC-SHA256(key, label +
    header + payload), else None: a forgery, or a message for another agent."""
    if attachment is None or len(attachment) < 32:
        return None
    mac, header = attachment[:32], attachment[32:]
    expected = hmac.new(key, label + header + payload, hashlib.sha256).digest()
    return header if hmac.compare_digest(mac, expected) else None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--connect", default="tcp/127.0.0.1:7450")
    parser.add_argument("--server", default="touchline")
    parser.add_argument("--match", default="match")
    parser.add_argument("--trials", type=int, default=0, help="leave after this many trials (0: play to the end)")
    parser.add_argument("--wait", type=float, default=30.0)
    args = parser.parse_args()
    base = f"touchline/{args.server}/{args.match}"

    config = zenoh.Config()
    config.insert_json5("mode", '"client"')
    config.insert_json5("scouting/multicast/enabled", "false")
    config.insert_json5("connect/endpoints", json.dumps([args.connect]))
    deadline = time.monotonic() + args.wait
    while True:  # a client session fails at once while the server is not up: retry
        try:
            session = zenoh.open(config)
            break
        except zenoh.ZError:
            if time.monotonic() > deadline:
                sys.exit(f"no server at {args.connect}")
            time.sleep(0.1)

    with session:
        # 1. wait for the server's liveliness token
        server_up = queue.SimpleQueue()
        alive = session.liveliness().declare_subscriber(f"{base}/alive/server", server_up.put, history=True)
        server_up.get(timeout=args.wait)
        # 2. join: a query on <base>/join with a JSON request; the reply (or error) is JSON too
        #    a fresh join id per join; a retry sends the same request, and gets the same reply
        join_id = secrets.token_hex(12)
        request = {"protocol": PROTOCOL, "join_id": join_id, "team": "offense", "role": "player", "name": "standalone"}
        reply = None
        while reply is None and time.monotonic() < deadline:
            for answer in session.get(f"{base}/join", payload=json.dumps(request), timeout=2.0):
                if answer.ok is None:
                    sys.exit(f"join refused: {answer.err.payload.to_string()}")
                reply = json.loads(answer.ok.payload.to_string())
        if reply is None:
            sys.exit("the server did not answer the join")
        print(
            f"joined seat {reply['seat']} ({reply['team']} {reply['unum']}), {reply['observation']['size']} features",
            flush=True,
        )
        key = bytes.fromhex(reply["key"])  # the seat key: never sent again, by anyone
        last_seq = [reply["seq"]]
        inbox = queue.SimpleQueue()
        errors, dropped = [], []

        def on_observation(sample):  # only the server's messages, each newer than the last, get through
            payload = sample.payload.to_bytes()
            attachment = sample.attachment.to_bytes() if sample.attachment is not None else None
            message = json.loads(payload) if signed(key, b"obs", payload, attachment) is not None else None
            if message is None or message["seq"] <= last_seq[0]:
                dropped.append(payload[:40])
                return
            last_seq[0] = message["seq"]
            inbox.put(message)

        def on_error(sample):
            payload = sample.payload.to_bytes()
            attachment = sample.attachment.to_bytes() if sample.attachment is not None else None
            if signed(key, b"err", payload, attachment) is not None:
                errors.append(payload.decode())

        # 3. subscribers and the publisher first, then presence: the server counts the seat as ours
        #    once the liveliness token appears
        observations = session.declare_subscriber(reply["keys"]["observation"], on_observation)
        error_replies = session.declare_subscriber(reply["keys"]["error"], on_error)
        actions = session.declare_publisher(reply["keys"]["action"], express=True)
        token = session.liveliness().declare_token(reply["liveliness"])
        played = 0
        while args.trials == 0 or played < args.trials:
            message = inbox.get(timeout=60)
            if message["type"] == "end":
                print(f"match ended: {message['reason']}", flush=True)
                break
            if message["status"] != "IN_GAME":
                played += 1
                print(f"trial {message['trial']}: {message['status']} after {message['cycle']} cycles", flush=True)
                continue
            action = {"trial": message["trial"], "cycle": message["cycle"], "action": decide(message["obs"])}
            payload = json.dumps(action).encode()
            actions.put(payload, attachment=hmac.new(key, b"act" + payload, hashlib.sha256).digest())
        print(f"errors: {len(errors)}", *errors[:3], flush=True)
        print(f"dropped messages: {len(dropped)}", flush=True)
        for entity in (actions, error_replies, observations, token, alive):
            entity.undeclare()


if __name__ == "__main__":
    main()
