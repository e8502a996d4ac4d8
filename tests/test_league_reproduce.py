"""``touchline reproduce {hfo,navigation,baselines}``: one command for the results pages; a page
rewritten from its results.json is byte for byte the committed one."""

import re
from pathlib import Path

import pytest

from league import cli

RESULTS = Path(__file__).resolve().parent.parent / "docs" / "results"


def test_navigation_page_from_its_results_is_the_committed_page(tmp_path, capsys):
    out = tmp_path / "navigation.md"
    argv = ["reproduce", "navigation", "--from-results", str(RESULTS / "navigation" / "results.json")]
    assert cli.main(argv + ["--out", str(out)]) == 0
    assert out.read_bytes() == (RESULTS / "navigation.md").read_bytes()
    # the plots written are the ones the page shows
    linked = re.findall(r"\]\(navigation/([\w.]+\.png)\)", out.read_text())
    assert "rooms.png" in linked and "curves.png" in linked
    assert sorted(p.name for p in (tmp_path / "navigation").glob("*.png")) == sorted(linked)


def test_baselines_page_names_its_command_and_the_settings(tmp_path, capsys):
    out = tmp_path / "baselines.md"
    assert cli.main(["reproduce", "baselines", "--trials", "3", "--seed", "2", "--out", str(out)]) == 0
    text = out.read_text()
    assert "Regenerate: `touchline reproduce baselines --trials 3 --seed 2`" in text
    assert [line.split(" | ")[0] for line in text.splitlines() if line.startswith("| ") and "%" in line] == [
        "| teacher",
        "| offense",
        "| random",
    ]


def test_an_experiment_is_required_and_settings_are_flags(capsys):
    with pytest.raises(SystemExit) as exit_:
        cli.main(["reproduce"])
    assert exit_.value.code == 2
    assert "{hfo,navigation,baselines}" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["reproduce", "navigation", "--help"])
    assert "--grid-sizes" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        cli.main(["reproduce", "hfo", "--help"])
    help_text = capsys.readouterr().out
    assert "--no-thesis-encoding" in help_text and "--dagger-samples" in help_text
