"""Server parameters: every physical constant, with rcssserver's names and defaults (v15-v19).

Where Touchline departs from rcssserver the field's comment says so. Load overrides from TOML with
``ServerParams.from_toml(path)`` (a ``[server]`` table or top-level keys).
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path


class ConfigError(ValueError):
    """A configuration file or value that cannot be used; the message names the problem."""


@dataclass(frozen=True)
class ServerParams:
    # geometry (metres)
    pitch_length: float = 105.0
    pitch_width: float = 68.0
    goal_width: float = 14.02
    goal_depth: float = 2.44
    goal_post_radius: float = 0.06
    penalty_area_length: float = 16.5
    penalty_area_width: float = 40.32
    ball_size: float = 0.085
    player_size: float = 0.3
    # motion (per 100 ms cycle)
    ball_decay: float = 0.94
    player_decay: float = 0.4
    ball_speed_max: float = 3.0
    player_speed_max: float = 1.05
    ball_accel_max: float = 2.7
    player_accel_max: float = 1.0
    # actuators
    kick_power_rate: float = 0.027
    dash_power_rate: float = 0.006
    kickable_margin: float = 0.7
    inertia_moment: float = 5.0
    max_power: float = 100.0
    #: HFO runs rcssserver 15, where backward dashes exist; rcssserver 17+ sets this to 0.
    min_dash_power: float = -100.0
    max_moment: float = 180.0
    side_dash_rate: float = 0.4
    back_dash_rate: float = 0.6
    # noise
    kick_rand: float = 0.1
    player_rand: float = 0.1
    ball_rand: float = 0.05
    # tackle and catch
    tackle_dist: float = 2.0
    tackle_back_dist: float = 0.0
    tackle_width: float = 1.25
    tackle_exponent: float = 6.0
    tackle_cycles: int = 10
    tackle_power_rate: float = 0.027
    max_tackle_power: float = 100.0
    catchable_area_l: float = 1.2
    catchable_area_w: float = 1.0
    catch_probability: float = 1.0
    # stamina (rcssserver's model without v13's stamina capacity)
    stamina_max: float = 8000.0
    stamina_inc_max: float = 45.0
    recover_dec_thr: float = 0.3
    recover_dec: float = 0.002
    recover_min: float = 0.5
    effort_dec_thr: float = 0.3
    effort_dec: float = 0.005
    effort_inc_thr: float = 0.6
    effort_inc: float = 0.01
    effort_min: float = 0.6
    # sensing
    visible_distance: float = 3.0
    view_width: float = 120.0  #: view cone in degrees: 60 narrow, 120 normal, 180 wide (synch-see mode)
    quantize_step: float = 0.1  #: for moving objects
    quantize_step_l: float = 0.01  #: for landmarks
    #: cycles an unseen object stays in a player's memory (agent2d's world model: ~30 cycles)
    memory_cycles: int = 30
    # simulation
    simulator_step_ms: int = 100
    #: largest distance a body may move in one physics substep; below ball_size + player_size
    #: (0.385 m) so a 3 m/cycle ball cannot tunnel through a player
    max_substep_distance: float = 0.3
    #: the same near a goal post: below ball_size + goal_post_radius (0.145 m)
    post_substep_distance: float = 0.12
    ball_elasticity: float = 0.5
    player_mass: float = 60.0
    ball_mass: float = 0.45

    @property
    def kickable_distance(self) -> float:
        return self.player_size + self.kickable_margin + self.ball_size

    @property
    def max_distance(self) -> float:
        """HFO's normaliser for proximities: the diagonal of half a pitch."""
        return math.hypot(self.pitch_length / 2, self.pitch_width)

    def replace(self, **changes) -> ServerParams:
        return dataclasses.replace(self, **changes)

    @classmethod
    def from_mapping(cls, values: dict) -> ServerParams:
        return _from_mapping(cls, values, "server")

    @classmethod
    def from_toml(cls, path: str | Path) -> ServerParams:
        data = load_toml(path)
        return cls.from_mapping(data.get("server", data))


def load_toml(path: str | Path) -> dict:
    path = Path(path)
    try:
        with path.open("rb") as handle:
            return tomllib.load(handle)
    except FileNotFoundError as error:
        raise ConfigError(f"{path}: no such file") from error
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: not valid TOML: {error}") from error


def _from_mapping(cls, values: dict, section: str):
    """Build a frozen config dataclass from a dict, naming unknown keys and wrong types."""
    if not isinstance(values, dict):
        raise ConfigError(f"[{section}] must be a table, got {type(values).__name__}")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - set(fields))
    if unknown:
        raise ConfigError(f"[{section}] unknown option(s): {', '.join(unknown)}")
    converted = {}
    for key, value in values.items():
        default = fields[key].default
        kind = type(default) if default is not dataclasses.MISSING and default is not None else None
        if kind is bool:
            if not isinstance(value, bool):
                raise ConfigError(f"[{section}] {key} must be true or false, got {value!r}")
        elif kind in (int, float):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(f"[{section}] {key} must be a number, got {value!r}")
            if kind is int and not float(value).is_integer():
                raise ConfigError(f"[{section}] {key} must be an integer, got {value!r}")
            if not math.isfinite(value):
                raise ConfigError(f"[{section}] {key} must be finite, got {value!r}")
            value = kind(value)
        elif kind is str and not isinstance(value, str):
            raise ConfigError(f"[{section}] {key} must be a string, got {value!r}")
        converted[key] = value
    try:
        return cls(**converted)
    except (TypeError, ValueError) as error:
        raise ConfigError(f"[{section}] {error}") from error
