#!/usr/bin/env python3
"""A Touchline agent that imports only zenoh and the standard library, written from docs/PROTOCOL.md.

It joins the offense, chases the ball, shoots at the goal and prints every trial's outcome:

    python examples/standalone_client.py --connect tcp/127.0.0.1:7450 --trials 1
"""

import argparse
import json
import math
import queue
import sys
import time

import zenoh

PROTOCOL = 1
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
        request = {"protocol": PROTOCOL, "team": "offense", "role": "player", "unum": None, "name": "standalone"}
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
        # 3. presence, then the per-cycle exchange
        token = session.liveliness().declare_token(reply["liveliness"])
        inbox = queue.SimpleQueue()
        errors = []
        observations = session.declare_subscriber(
            reply["keys"]["observation"], lambda sample: inbox.put(sample.payload.to_string())
        )
        error_replies = session.declare_subscriber(
            reply["keys"]["error"], lambda sample: errors.append(sample.payload.to_string())
        )
        actions = session.declare_publisher(reply["keys"]["action"], express=True)
        played = 0
        while args.trials == 0 or played < args.trials:
            message = json.loads(inbox.get(timeout=60))
            if message["type"] == "end":
                print(f"match ended: {message['reason']}", flush=True)
                break
            if message["status"] != "IN_GAME":
                played += 1
                print(f"trial {message['trial']}: {message['status']} after {message['cycle']} cycles", flush=True)
                continue
            actions.put(
                json.dumps(
                    {
                        "trial": message["trial"],
                        "cycle": message["cycle"],
                        "token": reply["token"],
                        "action": decide(message["obs"]),
                    }
                )
            )
        print(f"errors: {len(errors)}", *errors[:3], flush=True)
        for entity in (actions, error_replies, observations, token, alive):
            entity.undeclare()


if __name__ == "__main__":
    main()
