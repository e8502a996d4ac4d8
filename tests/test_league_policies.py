"""Every command resolves --policy the same way: built-in names, module:Class, checkpoint files."""

import subprocess
import sys

import pytest

import teachers
from league.policies import resolve_policy
from sim.params import ConfigError


def test_names_and_module_paths_resolve_to_policies():
    assert isinstance(resolve_policy("teacher"), teachers.ThesisTeacher)
    assert isinstance(resolve_policy("teachers:Teacher"), teachers.ThesisTeacher)


def test_unknown_names_and_broken_checkpoints_name_the_problem(tmp_path):
    with pytest.raises(ConfigError, match="unknown policy 'nobody'"):
        resolve_policy("nobody")
    broken = tmp_path / "broken.pt"
    broken.write_bytes(b"not a checkpoint")
    with pytest.raises(ConfigError, match="broken.pt"):
        resolve_policy(str(broken))


def test_play_refuses_a_broken_checkpoint_before_joining(tmp_path):
    broken = tmp_path / "model.pt"
    broken.write_bytes(b"\x00" * 10)
    result = subprocess.run(
        [sys.executable, "-m", "league.cli", "play", "--policy", str(broken), "--team", "offense", "--wait", "1"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2
    assert "model.pt" in result.stderr
