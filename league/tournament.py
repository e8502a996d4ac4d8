"""Tournament files: who plays, in which roles, under which HFO configuration, how many trials.

A tournament file is TOML::

    [tournament]
    name = "default"          # names the tournament in the store and the report
    seed = 1                  # trial k of every pairing is seeded trial_seed(seed, k)
    trials = 1000             # trials per pairing
    store = "results.sqlite"  # the results store, relative to this file (default: <name>.sqlite)
    match_logs = true         # keep every trial as a match log beside the store

    [hfo]                     # HFOConfig fields (trials and seed come from [tournament])
    offense = 1
    defense = 1

    [server]                  # optional ServerParams overrides

    [remote]                  # where remote participants join (zenoh), see league.remote
    server = "touchline"
    listen = ["tcp/127.0.0.1:7450"]

    [execution]
    backend = "process"       # "process" (a local pool) or "ray"
    workers = 2               # worker processes (0: one per CPU core)
    batch = 50                # trials per committed batch
    ray_address = ""          # "" starts a local Ray instance; "auto" or an address joins a cluster

    [[participant]]
    name = "teacher"
    policy = "teacher"        # a built-in name or module:Class ...
    roles = ["offense"]

    [[participant]]
    name = "mlp"
    checkpoint = "agents/mlp.pt"   # ... or a checkpoint loaded with agents.hfo.policy.load_policy ...
    roles = ["offense"]

    [[participant]]
    name = "dagger"
    learned = "dagger"        # ... or a default learned agent: mlp, lstm, dagger (see league.learned) ...
    roles = ["offense"]

    [learned]                 # optional: where learned agents are cached, what they learn from
    cache = "../../runs/agents"   # relative to this file
    samples = 20000
    seed = 101

    [[participant]]
    name = "visitor"
    remote = true             # ... or an agent that joins over zenoh under this name
    join_timeout = 30.0
    roles = ["offense"]

    [[lineup]]                # optional: explicit line-ups of several participants
    name = "teacher+offense"
    side = "offense"
    members = ["teacher", "offense"]

Line-ups: every participant with a role forms the line-up that fills all seats of that side with
copies of itself; ``[[lineup]]`` tables add mixed line-ups (one member per seat, the goalie first
on defense). The format is a round robin: every offense line-up plays every defense line-up.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

from sim.config import ConfigError, check_ranges, load_toml, ranged
from sim.config import from_mapping as load_mapping
from sim.hfo import HFOConfig
from sim.params import ServerParams

ROLES = ("offense", "defense")
BACKENDS = ("process", "ray")
NOBODY = "nobody"  # the defense line-up of an HFO configuration with no defenders


@dataclass(frozen=True)
class Participant:
    name: str
    kind: str  #: "builtin" (a teachers.make name or module:Class), "checkpoint", "learned" or "remote"
    source: str  #: the policy name, checkpoint path, learned-agent name or remote agent name
    roles: tuple[str, ...]
    join_timeout: float = 30.0
    action_timeout: float = 1.0

    def describe(self) -> str:
        return f"{self.kind}:{self.source}"


@dataclass(frozen=True)
class Lineup:
    name: str
    side: str
    members: tuple[str, ...]  #: participant names, one per seat of the side


@dataclass(frozen=True)
class Pairing:
    offense: Lineup
    defense: Lineup

    @property
    def name(self) -> str:
        return f"{self.offense.name} v {self.defense.name}"


@dataclass(frozen=True)
class Execution:
    """``[execution]``: how the trials run (not part of the fingerprint)."""

    backend: str = "process"  #: "process" (a local pool) or "ray"
    workers: int = ranged(2, ">= 0")  #: worker processes (0: one per CPU core)
    batch: int = ranged(50, ">= 1")  #: trials per committed batch
    ray_address: str = ""  #: "" starts a local Ray instance; "auto" or an address joins a cluster

    def __post_init__(self):
        problems = check_ranges(self)
        if self.backend not in BACKENDS:
            problems.append(f"backend: must be one of {', '.join(BACKENDS)}, got {self.backend!r}")
        if problems:
            raise ConfigError("; ".join(problems))


@dataclass(frozen=True)
class Tournament:
    name: str
    seed: int
    trials: int
    hfo: HFOConfig
    server: ServerParams
    participants: tuple[Participant, ...]
    lineups: tuple[Lineup, ...]
    execution: Execution
    store: Path
    match_logs: bool = True
    remote: dict = field(default_factory=lambda: {"server": "touchline", "listen": ["tcp/127.0.0.1:7450"]})
    source: Path | None = field(default=None, compare=False)
    learned: dict = field(default_factory=dict)  #: ``[learned]``: cache (absolute), samples, seed

    @property
    def participant(self) -> dict[str, Participant]:
        return {p.name: p for p in self.participants}

    def side(self, side: str) -> list[Lineup]:
        return [lineup for lineup in self.lineups if lineup.side == side]

    def pairings(self) -> list[Pairing]:
        """The round robin: every offense line-up against every defense line-up, in file order."""
        defense = self.side("defense") if self.hfo.defense else [Lineup(NOBODY, "defense", ())]
        return [Pairing(o, d) for o in self.side("offense") for d in defense]

    @property
    def log_dir(self) -> Path:
        return self.store.parent / f"{self.store.stem}-logs"

    def fingerprint(self) -> dict:
        """Everything that decides which trials are played and how: resuming requires it unchanged.
        Execution settings are left out, so a run may resume with more workers or another backend."""
        return {
            "name": self.name,
            "seed": self.seed,
            "trials": self.trials,
            "hfo": dataclasses.asdict(self.hfo),
            "server": dataclasses.asdict(self.server),
            "match_logs": self.match_logs,
            "participants": [dataclasses.asdict(p) for p in self.participants],
            "lineups": [dataclasses.asdict(lineup) for lineup in self.lineups],
            # what the learned agents learn from decides how they play; where they are cached does not
            **(
                {"learned": {k: v for k, v in dataclasses.asdict(self.learned_settings()).items() if k != "cache"}}
                if any(p.kind == "learned" for p in self.participants)
                else {}
            ),
        }

    def learned_settings(self):
        """``league.learned.LearnedSettings`` from the ``[learned]`` table."""
        from league.learned import LearnedSettings

        return LearnedSettings(**self.learned)

    def fingerprint_hash(self) -> str:
        return hashlib.sha256(json.dumps(self.fingerprint(), sort_keys=True).encode()).hexdigest()


# -- parsing: the file's tables, typed (sim.config checks keys, types and ranges) ---------------------
@dataclass(frozen=True)
class _Head:
    """``[tournament]``."""

    name: str
    seed: int = ranged(0, ">= 0")
    trials: int = ranged(100, ">= 1")
    store: str | None = None  #: default: <name>.sqlite
    match_logs: bool = True


@dataclass(frozen=True)
class _Remote:
    """``[remote]``."""

    server: str = "touchline"
    listen: tuple[str, ...] | str = ("tcp/127.0.0.1:7450",)


@dataclass(frozen=True)
class _Learned:
    """``[learned]``; unset keys take ``league.learned.LearnedSettings``'s defaults."""

    cache: str | None = None
    samples: int | None = ranged(None, ">= 100")
    seed: int | None = ranged(None, ">= 0")


@dataclass(frozen=True)
class _ParticipantTable:
    """``[[participant]]``: a name, exactly one source, roles."""

    name: str
    policy: str | None = None
    checkpoint: str | None = None
    learned: str | None = None
    remote: bool | str | None = None
    roles: tuple[str, ...] | str = ()
    join_timeout: float = ranged(30.0, "> 0")
    action_timeout: float = ranged(1.0, "> 0")


@dataclass(frozen=True)
class _LineupTable:
    """``[[lineup]]``."""

    name: str
    side: str
    members: tuple[str, ...]


@dataclass(frozen=True)
class _File:
    tournament: _Head
    hfo: HFOConfig = field(default_factory=HFOConfig)
    server: ServerParams = field(default_factory=ServerParams)
    execution: Execution = field(default_factory=Execution)
    remote: _Remote = field(default_factory=_Remote)
    learned: _Learned = field(default_factory=_Learned)
    participant: list[_ParticipantTable] = field(default_factory=list)
    lineup: list[_LineupTable] = field(default_factory=list)


def _fail(where: str, message: str):
    raise ConfigError(f"{where}: {message}")


def _participant(where: str, table: _ParticipantTable, base: Path) -> Participant:
    name = table.name
    if not name.strip():
        _fail(where, "needs a name (a non-empty string)")
    where = f"{where} ({name!r})"
    if name == NOBODY or " v " in name:
        _fail(where, f"the name {name!r} is reserved or ambiguous")
    sources = [key for key in ("policy", "checkpoint", "learned", "remote") if getattr(table, key) is not None]
    if len(sources) != 1:
        _fail(
            where,
            "needs exactly one of policy = NAME, checkpoint = PATH, learned = NAME, remote = true"
            + (f" (got {', '.join(sources)})" if sources else ""),
        )
    kind = sources[0]
    value = getattr(table, kind)
    if kind == "remote":
        if value is True:
            value = name
        if not isinstance(value, str) or not value:
            _fail(where, "remote must be true or the agent's name")
        kind_name, source = "remote", value
    else:
        if not value:
            _fail(where, f"{kind} must be a non-empty string")
        if kind == "policy":
            import teachers

            if value not in teachers.BUILTIN and ":" not in value:
                _fail(where, f"unknown policy {value!r}; built-in: {', '.join(teachers.BUILTIN)}, or module:Class")
            kind_name, source = "builtin", value
        elif kind == "checkpoint":
            path = Path(value) if Path(value).is_absolute() else base / value
            if not path.exists():
                _fail(where, f"checkpoint {str(path)!r} does not exist")
            kind_name, source = "checkpoint", str(path.resolve())
        else:
            from league.learned import check_name

            try:
                check_name(value)
            except ConfigError as error:
                _fail(where, str(error))
            kind_name, source = "learned", value
    roles = [table.roles] if isinstance(table.roles, str) else list(table.roles)
    if not roles or any(role not in ROLES for role in roles):
        _fail(where, f"roles must be a non-empty list of {' / '.join(ROLES)}, got {roles!r}")
    return Participant(
        name=name,
        kind=kind_name,
        source=source,
        roles=tuple(dict.fromkeys(roles)),
        join_timeout=table.join_timeout,
        action_timeout=table.action_timeout,
    )


def from_mapping(data: dict, base: Path, source: Path | None = None) -> Tournament:
    """Build and validate a tournament from parsed TOML; ``base`` resolves relative paths."""
    label = str(source) if source else "tournament"
    if isinstance(data, dict) and "tournament" not in data:
        _fail(label, "missing the [tournament] table (name, seed, trials)")
    hfo_table = data.get("hfo", {}) if isinstance(data, dict) else {}
    for key in ("trials", "seed"):
        if isinstance(hfo_table, dict) and key in hfo_table:
            _fail(f"{label} [hfo]", f"{key} is set in [tournament], not [hfo]")
    file = load_mapping(_File, data, label)
    head = file.tournament
    if not head.name.strip():
        _fail(f"{label} [tournament]", "needs a name (a non-empty string)")
    store = f"{head.name}.sqlite" if head.store is None else head.store
    if not store:
        _fail(f"{label} [tournament] store", "must be a path")
    store_path = Path(os.path.normpath(Path(store) if Path(store).is_absolute() else base / store))
    hfo = file.hfo.replace(trials=head.trials, seed=head.seed)

    listen = [file.remote.listen] if isinstance(file.remote.listen, str) else list(file.remote.listen)
    if not all("/" in endpoint for endpoint in listen):
        _fail(f"{label} [remote]", f"listen must be a list of zenoh endpoints like 'tcp/127.0.0.1:7450', got {listen}")
    remote = {"server": file.remote.server, "listen": listen}

    learned = {key: value for key, value in dataclasses.asdict(file.learned).items() if value is not None}
    if "cache" in learned:
        cache = learned["cache"]
        if not cache:
            _fail(f"{label} [learned] cache", "must be a directory path")
        learned["cache"] = str(Path(cache) if Path(cache).is_absolute() else (base / cache).resolve())

    if not file.participant:
        _fail(label, "needs at least one [[participant]] table")
    participants = [_participant(f"{label} participant {i + 1}", t, base) for i, t in enumerate(file.participant)]
    names = [p.name for p in participants]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        _fail(label, f"participant name(s) used twice: {', '.join(duplicates)}")

    seats = {"offense": hfo.offense, "defense": hfo.defense}
    lineups = [
        Lineup(p.name, role, (p.name,) * seats[role]) for p in participants for role in p.roles if seats[role] > 0
    ]
    for i, table in enumerate(file.lineup):
        where = f"{label} lineup {i + 1}"
        if not table.name:
            _fail(where, "needs a name")
        if table.side not in ROLES:
            _fail(where, f"side must be one of {' / '.join(ROLES)}, got {table.side!r}")
        if len(table.members) != seats[table.side]:
            _fail(
                where,
                f"members must list {seats[table.side]} participant(s), one per {table.side} seat, "
                f"got {list(table.members)!r}",
            )
        for member in table.members:
            if member not in names:
                _fail(where, f"unknown participant {member!r}")
        if any(lu.name == table.name and lu.side == table.side for lu in lineups):
            _fail(where, f"line-up name {table.name!r} is already used on {table.side}")
        lineups.append(Lineup(table.name, table.side, table.members))
    for side in ROLES:
        if seats[side] and not any(lu.side == side for lu in lineups):
            _fail(label, f'{hfo.offense}v{hfo.defense} needs at least one {side} participant (roles = ["{side}"])')
    return Tournament(
        name=head.name,
        seed=head.seed,
        trials=head.trials,
        hfo=hfo,
        server=file.server,
        participants=tuple(participants),
        lineups=tuple(lineups),
        execution=file.execution,
        store=store_path,
        match_logs=head.match_logs,
        remote=remote,
        source=source,
        learned=learned,
    )


def load(path: str | os.PathLike) -> Tournament:
    """Read and validate a tournament file; every problem raises ``ConfigError`` naming it."""
    path = Path(path)
    return from_mapping(load_toml(path), path.resolve().parent, source=path)


__all__ = ["Execution", "Lineup", "NOBODY", "Pairing", "Participant", "Tournament", "from_mapping", "load"]
