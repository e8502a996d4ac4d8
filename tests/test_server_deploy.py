"""docs/DEPLOY.md's zenoh configs are ones zenoh accepts, and the server's --zenoh-config is used."""

from __future__ import annotations

import re

import pytest
import zenoh
from server_support import ROOT, free_endpoint

from sim.params import ConfigError
from sim.server import zenoh_config

BLOCKS = re.findall(r"```json5\n(.*?)```", (ROOT / "docs" / "DEPLOY.md").read_text(), re.S)


def test_the_page_has_router_tls_password_and_access_control_configs():
    text = "\n".join(BLOCKS)
    assert len(BLOCKS) >= 6
    for option in ('mode: "router"', "tls:", "usrpwd:", "access_control:"):
        assert option in text


@pytest.mark.parametrize("block", BLOCKS, ids=[f"block{i}" for i in range(len(BLOCKS))])
def test_every_config_on_the_page_loads(block):
    zenoh.Config.from_json5(block)


def test_a_zenoh_config_file_is_the_base_and_the_flags_override_its_endpoints(tmp_path):
    endpoint = free_endpoint()
    path = tmp_path / "zenoh.json5"
    path.write_text(
        '{ mode: "client", connect: { endpoints: ["tcp/127.0.0.1:1"] }, '
        'scouting: { multicast: { enabled: false } }, metadata: { name: "from-file" } }'
    )
    config = zenoh_config(connect=[endpoint], file=str(path))
    assert endpoint in config.get_json("connect/endpoints")
    assert "from-file" in config.get_json("metadata")
    with pytest.raises(ConfigError, match="zenoh config"):
        zenoh_config(file=str(tmp_path / "missing.json5"))
