#!/usr/bin/env python3
"""A zenoh router in one Python process, for machines without ``zenohd``: the eclipse-zenoh package
opens a session in router mode from a JSON5 config (endpoints, TLS, user/password, access control)
as ``zenohd --config`` does (docs/DEPLOY.md).

    python examples/zenoh_router.py --config router.json5

It prints ``router ready`` once it listens, and runs until SIGINT or SIGTERM.
"""

import argparse
import signal
import sys
import threading

import zenoh


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", required=True, help='the router\'s zenoh JSON5 config (mode: "router")')
    args = parser.parse_args()
    config = zenoh.Config.from_file(args.config)
    if config.get_json("mode") != '"router"':
        sys.exit(f'{args.config}: mode must be "router", got {config.get_json("mode")}')
    stop = threading.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop.set())
    with zenoh.open(config):
        print(f"router ready: listening on {config.get_json('listen/endpoints')}", flush=True)
        while not stop.wait(0.5):
            pass


if __name__ == "__main__":
    main()
