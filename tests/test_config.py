"""The one config loader (sim.config): types, unknown keys, ranges, nested tables, the file named."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import pytest

from sim.config import ConfigError, Range, from_mapping, load_toml, ranged
from sim.hfo import HFOConfig
from sim.params import ServerParams


@dataclass(frozen=True)
class Inner:
    rate: float = ranged(0.5, "[0, 1]")
    label: str = "x"


@dataclass(frozen=True)
class Outer:
    count: int = ranged(1, ">= 1")
    ratio: float = 0.25
    on: bool = False
    name: str = "a"
    widths: tuple[int, ...] = (3,)
    inner: Inner = field(default_factory=Inner)
    items: list[Inner] = field(default_factory=list)
    either: bool | str = False
    path: Path | None = None


def test_values_are_converted_to_the_annotated_types():
    loaded = from_mapping(
        Outer,
        {
            "count": 3,
            "ratio": 1,
            "on": True,
            "widths": [1, 2],
            "inner": {"rate": 1},
            "items": [{"label": "p"}, {}],
            "either": "yes",
            "path": "a/b",
        },
        "t.toml",
    )
    assert loaded == Outer(3, 1.0, True, "a", (1, 2), Inner(1.0), [Inner(label="p"), Inner()], "yes", Path("a/b"))
    assert type(loaded.ratio) is float and type(loaded.widths) is tuple
    assert from_mapping(Outer, {}, "t.toml") == Outer()


@pytest.mark.parametrize(
    "values, message",
    [
        ({"count": 2.0}, "t.toml count: must be an integer, got 2.0"),
        ({"count": True}, "t.toml count: must be an integer, got True"),
        ({"count": 2**70}, "t.toml count: must be an integer that fits in 64 bits"),
        ({"count": 0}, "t.toml count: must be >= 1, got 0"),
        ({"ratio": "high"}, "t.toml ratio: must be a number, got 'high'"),
        ({"ratio": float("nan")}, "t.toml ratio: must be a finite number, got nan"),
        ({"ratio": float("inf")}, "t.toml ratio: must be a finite number, got inf"),
        ({"on": 1}, "t.toml on: must be true or false, got 1"),
        ({"name": 5}, "t.toml name: must be a string, got 5"),
        ({"widths": 3}, "t.toml widths: must be a list of integers, got 3"),
        ({"widths": [1, 2.5]}, "t.toml widths 2: must be an integer, got 2.5"),
        ({"inner": 3}, "t.toml inner: must be a table, got 3"),
        ({"inner": {"rate": 2}}, "t.toml [inner] rate: must be in [0, 1], got 2"),
        ({"inner": {"rat": 2}}, "t.toml [inner]: unknown key(s) rat (known: label, rate)"),
        ({"items": [{}, {"label": 1}]}, "t.toml [[items]] 2 label: must be a string, got 1"),
        ({"either": 3}, "t.toml either: must be true or false or a string, got 3"),
        ({"colour": "red", "count": 1}, "t.toml: unknown key(s) colour (known: count, either, inner, items"),
    ],
)
def test_wrong_values_name_the_key_and_where(values, message):
    with pytest.raises(ConfigError) as error:
        from_mapping(Outer, values, "t.toml")
    assert message in str(error.value)


def test_missing_required_keys_are_named():
    @dataclass(frozen=True)
    class Needs:
        name: str
        size: int = 1

    with pytest.raises(ConfigError, match=r"t.toml \[x\]: missing key\(s\) name"):
        from_mapping(Needs, {"size": 2}, "t.toml [x]")


def test_ranges_parse_their_written_form():
    assert 0 in Range.parse("[0, 1]") and 1 in Range.parse("[0, 1]") and 1.01 not in Range.parse("[0, 1]")
    assert 0 not in Range.parse("(0, 360]") and 360 in Range.parse("(0, 360]")
    assert 0 not in Range.parse("> 0") and 0 in Range.parse(">= 0") and 1 not in Range.parse("< 1")
    assert float("nan") not in Range.parse(">= 0")
    with pytest.raises(ValueError, match="not a range"):
        Range.parse("0..1")


def test_a_file_is_named_with_its_table(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[server]\nball_decay = -5\n")
    with pytest.raises(ConfigError, match=rf"{path} \[server\] ball_decay: must be in \[0, 1\], got -5"):
        ServerParams.from_toml(path)
    path.write_text("[hfo]\nframes_per_trial = 1e300\n")
    with pytest.raises(ConfigError, match=rf"{path} \[hfo\] frames_per_trial: must be an integer, got 1e\+300"):
        HFOConfig.from_toml(path)
    path.write_text("[serv]\n[hfo]\n")
    with pytest.raises(ConfigError, match=rf"{path}: unknown table\(s\) serv \(known: hfo, server\)"):
        load_toml(path, tables=("hfo", "server"))
    with pytest.raises(ConfigError, match="no such file"):
        load_toml(tmp_path / "missing.toml")


@pytest.mark.parametrize(
    "key, value",
    [
        ("ball_decay", -5),
        ("player_decay", 1.5),
        ("catch_probability", 2),
        ("ball_size", 0),
        ("player_size", -0.3),
        ("ball_speed_max", 0),
        ("kick_rand", -0.1),
        ("view_width", 0),
        ("view_width", 361),
        ("quantize_step", 0),
        ("simulator_step_ms", 0),
        ("stamina_max", 0),
        ("effort_min", 1.2),
        ("tackle_cycles", -1),
        ("max_moment", 200),
        ("min_dash_power", 10),
        ("min_dash_power", -150),
    ],
)
def test_server_params_refuse_physically_meaningless_values(key, value):
    with pytest.raises(ConfigError, match=key):
        ServerParams.from_mapping({key: value})
    with pytest.raises(ConfigError, match=key):
        ServerParams(**{key: value})


@pytest.mark.parametrize(
    "values",
    [
        {},
        {"min_dash_power": 0.0},  # rcssserver 17+
        {"view_width": 60.0},  # narrow
        {"view_width": 180.0},  # wide
        {"ball_rand": 0.0, "kick_rand": 0.0, "player_rand": 0.0},
        {"ball_decay": 1.0, "player_decay": 0.0},
        {"tackle_back_dist": 0.5, "catch_probability": 0.9},
        {"simulator_step_ms": 50, "stamina_max": 8000},
    ],
)
def test_server_params_take_legitimate_rcssserver_settings(values):
    assert ServerParams.from_mapping(values) == ServerParams(**{**ServerParams().__dict__, **values})


# -- the commands refuse what they would otherwise ignore or override ---------------------------------
def _run(capsys, *argv) -> str:
    from league.cli import main

    assert main(list(argv)) == 2
    return capsys.readouterr().err


def test_serve_refuses_a_misspelled_table(tmp_path, capsys):
    path = tmp_path / "serve.toml"
    path.write_text('[serv]\nmode = "sync"\n[seats]\noffense = ["remote"]\n')
    message = _run(capsys, "serve", "--config", str(path))
    assert f"{path}: unknown table(s) serv (known: hfo, seats, serve, server)" in message
    path.write_text('[seats]\noffense = ["remote", 3]\n')
    assert f"{path} [seats] offense 2: must be a string, got 3" in _run(capsys, "serve", "--config", str(path))
    path.write_text('[arena]\ntask = "Grid"\n[server]\nball_decay = 0.5\n')
    assert "an arena session takes no [server] table" in _run(capsys, "serve", "--config", str(path))


def test_hfo_and_evaluate_refuse_a_misspelled_table(tmp_path, capsys):
    path = tmp_path / "trials.toml"
    path.write_text("[hfo]\ntrials = 3\n[sever]\nball_decay = 0.5\n")
    message = _run(capsys, "hfo", "--config", str(path))
    assert f"{path}: unknown table(s) sever (known: hfo, server)" in message
    message = _run(capsys, "evaluate", "--config", str(path), "--policy", "random", "--trials", "2")
    assert f"{path}: unknown table(s) sever (known: hfo)" in message


def test_record_refuses_team_sizes_it_cannot_record(tmp_path, capsys):
    path = tmp_path / "record.toml"
    out = str(tmp_path / "demos")
    path.write_text("[hfo]\ndefense = 2\n")
    message = _run(capsys, "record", "--config", str(path), "--out", out, "--samples", "10")
    assert f"{path} [hfo]: offense = 1, defense = 2: record plays --policy in the one offense seat" in message
    path.write_text("[hfo]\ntrials = 5\n")
    assert "record stops at --samples" in _run(capsys, "record", "--config", str(path), "--out", out)
    path.write_text("[server]\nball_decay = 0.5\n")
    assert "unknown table(s) server (known: hfo)" in _run(capsys, "record", "--config", str(path), "--out", out)


def test_record_takes_the_seed_of_its_config(tmp_path):
    from agents.hfo.data import load as load_demonstrations
    from league.cli import main

    path = tmp_path / "record.toml"
    path.write_text('[hfo]\nseed = 5\nfeatures = "high"\n')
    assert main(["record", "--config", str(path), "--out", str(tmp_path / "a"), "--samples", "30"]) == 0
    assert main(["record", "--out", str(tmp_path / "b"), "--samples", "30"]) == 0
    from_file, default = load_demonstrations(tmp_path / "a"), load_demonstrations(tmp_path / "b")
    assert (from_file.meta["seed"], from_file.meta["features"]["set"]) == (5, "high")
    assert (default.meta["seed"], default.meta["features"]["set"]) == (1, "low")


@pytest.mark.parametrize(
    "tables, message",
    [
        ("[dagger]\n[hfo]\ndefense = 2\n", "[hfo]: offense = 1, defense = 2: DAgger plays the learner against"),
        ("[dagger]\niterations = 0\n", "[dagger] iterations: must be >= 1, got 0"),
        ('[dagger]\nbeta = { schedule = "cosine" }\n', "[dagger]: unknown beta schedule 'cosine'"),
        ('[dagger]\nteacher = "nobody"\n', "[dagger]: unknown policy 'nobody'"),
        ("[dagger]\nwarm_start = 1\n", "[dagger] warm_start: must be true or false, got 1"),
    ],
)
def test_train_checks_the_whole_file_before_training(tmp_path, capsys, tables, message):
    path = tmp_path / "train.toml"
    # no demonstrations exist: a file that passed its checks would fail on the data instead
    path.write_text(f'[train]\ndata = "{tmp_path / "none"}"\nout = "{tmp_path / "m.pt"}"\n{tables}')
    assert f"{path} {message}" in _run(capsys, "train", "--config", str(path))


@pytest.mark.parametrize(
    "values, message",
    [
        ({"hidden": [100, "x"]}, "[train] hidden 2: must be an integer, got 'x'"),
        ({"hidden": []}, "hidden must list one or more widths >= 1, got []"),
        ({"learning_rate": 0}, "[train] learning_rate: must be > 0, got 0"),
        ({"validation_fraction": 1.0}, "[train] validation_fraction: must be in (0, 1), got 1.0"),
        ({"shuffle": "yes"}, "[train] shuffle: must be true or false, got 'yes'"),
        ({"max_epochs": 10.0}, "[train] max_epochs: must be an integer, got 10.0"),
    ],
)
def test_train_config_types_and_ranges(values, message):
    from agents.hfo.train import TrainConfig

    with pytest.raises(ConfigError) as error:
        TrainConfig.from_mapping(values)
    assert message in str(error.value)
