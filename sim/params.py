"""Server parameters: every physical constant, with rcssserver's names and the values HFO's
rcssserver 15 runs with.

HFO's launcher (``bin/HFO``) changes none of the physical parameters (only ``player_rand``,
``ball_rand``, ``kick_rand`` and ``wind_rand`` to 0 with ``--deterministic``), so the defaults are
rcssserver 15's (``ServerParam`` in src/serverparam.cpp) and its default player type's. Where
Touchline departs from rcssserver the field's comment says so (docs/FIDELITY.md lists the rules).
Each field carries the range of values that mean something physically
(``ranged(default, "[0, 1]")``, see ``sim.config``): decays, probabilities and thresholds in [0, 1],
sizes and speed limits positive, rates and noise non-negative; anything outside is refused with the
key named. The pitch's dimensions (``FIXED_FIELDS``) are rcssserver's: other values are refused (see
``sim.geometry``). Load overrides from the ``[server]`` table of a TOML file with ``ServerParams.from_toml(path)``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from sim.config import ConfigError, check_ranges, from_mapping, load_toml, ranged

#: rcssserver's pitch, which no configuration may change (see sim.geometry)
FIXED_FIELDS = ("pitch_length", "pitch_width", "goal_width", "penalty_area_length", "penalty_area_width")


@dataclass(frozen=True)
class ServerParams:
    # geometry (metres)
    pitch_length: float = ranged(105.0, "> 0")
    pitch_width: float = ranged(68.0, "> 0")
    goal_width: float = ranged(14.02, "> 0")
    goal_depth: float = ranged(2.44, "> 0")
    goal_post_radius: float = ranged(0.06, "> 0")
    penalty_area_length: float = ranged(16.5, "> 0")
    penalty_area_width: float = ranged(40.32, "> 0")
    ball_size: float = ranged(0.085, "> 0")
    player_size: float = ranged(0.3, "> 0")
    # motion (per 100 ms cycle)
    ball_decay: float = ranged(0.94, "[0, 1]")
    player_decay: float = ranged(0.4, "[0, 1]")
    ball_speed_max: float = ranged(3.0, "> 0")
    player_speed_max: float = ranged(1.05, "> 0")
    ball_accel_max: float = ranged(2.7, "> 0")
    player_accel_max: float = ranged(1.0, "> 0")
    # actuators
    kick_power_rate: float = ranged(0.027, ">= 0")
    dash_power_rate: float = ranged(0.006, ">= 0")
    kickable_margin: float = ranged(0.7, ">= 0")
    inertia_moment: float = ranged(5.0, ">= 0")
    max_power: float = ranged(100.0, "> 0")
    #: the least kick power (rcssserver's minpower: a negative kick pushes the ball backwards)
    min_power: float = ranged(-100.0, "<= 0")
    #: HFO runs rcssserver 15, where backward dashes exist; rcssserver 17+ sets this to 0.
    min_dash_power: float = ranged(-100.0, "<= 0")
    max_moment: float = ranged(180.0, "(0, 180]")
    side_dash_rate: float = ranged(0.4, ">= 0")
    back_dash_rate: float = ranged(0.6, ">= 0")
    #: the server rounds every dash direction to a multiple of this (degrees; 0: any direction)
    dash_angle_step: float = ranged(45.0, "[0, 180]")
    #: stamina a dash may use beyond what is left (rcssserver 13+; stamina never goes below 0)
    extra_stamina: float = ranged(50.0, ">= 0")
    # noise
    kick_rand: float = ranged(0.1, ">= 0")
    player_rand: float = ranged(0.1, ">= 0")
    ball_rand: float = ranged(0.05, ">= 0")
    # tackle and catch
    tackle_dist: float = ranged(2.0, ">= 0")
    tackle_back_dist: float = ranged(0.0, ">= 0")
    tackle_width: float = ranged(1.25, "> 0")
    tackle_exponent: float = ranged(6.0, ">= 0")
    #: a tackle's length: the tackler's commands of the next tackle_cycles - 1 cycles are ignored
    tackle_cycles: int = ranged(10, ">= 0")
    tackle_power_rate: float = ranged(0.027, ">= 0")
    max_tackle_power: float = ranged(100.0, ">= 0")
    #: the power of a tackle straight backwards (rcssserver 13+: 0)
    max_back_tackle_power: float = ranged(0.0, ">= 0")
    #: a tackle's noise is kick_rand times this
    tackle_rand_factor: float = ranged(2.0, ">= 0")
    catchable_area_l: float = ranged(1.2, "> 0")
    catchable_area_w: float = ranged(1.0, "> 0")
    catch_probability: float = ranged(1.0, "[0, 1]")
    #: after every catch attempt the goalie cannot catch for this many cycles (the attempt's included)
    catch_ban_cycle: int = ranged(5, ">= 0")
    # stamina (rcssserver's model without v14's stamina capacity: 130600, more than a trial uses)
    stamina_max: float = ranged(8000.0, "> 0")
    stamina_inc_max: float = ranged(45.0, ">= 0")
    recover_dec_thr: float = ranged(0.3, "[0, 1]")
    recover_dec: float = ranged(0.002, "[0, 1]")
    recover_min: float = ranged(0.5, "[0, 1]")
    effort_dec_thr: float = ranged(0.3, "[0, 1]")
    effort_dec: float = ranged(0.005, "[0, 1]")
    effort_inc_thr: float = ranged(0.6, "[0, 1]")
    effort_inc: float = ranged(0.01, "[0, 1]")
    effort_min: float = ranged(0.6, "[0, 1]")
    # sensing
    visible_distance: float = ranged(3.0, ">= 0")
    #: rcssserver's visible_angle: the normal view's width in degrees (narrow is half, wide twice)
    view_width: float = ranged(90.0, "(0, 360]")
    quantize_step: float = ranged(0.1, "> 0")  #: for moving objects
    quantize_step_l: float = ranged(0.01, "> 0")  #: for landmarks
    #: cycles an unseen object stays in a player's memory (agent2d's world model: ~30 cycles)
    memory_cycles: int = ranged(30, ">= 0")
    # simulation
    simulator_step_ms: int = ranged(100, ">= 1")

    def __post_init__(self):
        problems = check_ranges(self)
        defaults = {f.name: f.default for f in dataclasses.fields(self)}
        problems += [
            f"{name} is fixed at {defaults[name]} (rcssserver's pitch, which the feature vectors and the teachers"
            f" assume), got {getattr(self, name)!r}"
            for name in FIXED_FIELDS
            if getattr(self, name) != defaults[name]
        ]
        if self.min_dash_power < -self.max_power:
            problems.append(f"min_dash_power must be >= -max_power ({-self.max_power}), got {self.min_dash_power}")
        if problems:
            raise ConfigError("server params: " + "; ".join(problems))

    def replace(self, **changes) -> ServerParams:
        return dataclasses.replace(self, **changes)

    @classmethod
    def from_mapping(cls, values: Mapping, where: str = "[server]") -> ServerParams:
        return from_mapping(cls, values, where)

    @classmethod
    def from_toml(cls, path: str | Path) -> ServerParams:
        """The ``[server]`` table of a TOML file (defaults where it has none)."""
        return cls.from_mapping(load_toml(path).get("server", {}), f"{path} [server]")


__all__ = ["ConfigError", "ServerParams", "load_toml"]
