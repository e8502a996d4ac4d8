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

from sim.hfo import HFOConfig
from sim.params import ConfigError, ServerParams, load_toml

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
    backend: str = "process"
    workers: int = 2
    batch: int = 50
    ray_address: str = ""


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


# -- parsing -----------------------------------------------------------------------------------------
_TOP = {"tournament", "hfo", "server", "execution", "remote", "participant", "lineup", "learned"}
_LEARNED_KEYS = {"cache", "samples", "seed"}
_REMOTE_KEYS = {"server", "listen"}
_TOURNAMENT_KEYS = {"name", "seed", "trials", "store", "match_logs"}
_PARTICIPANT_KEYS = {"name", "policy", "checkpoint", "learned", "remote", "roles", "join_timeout", "action_timeout"}
_LINEUP_KEYS = {"name", "side", "members"}


def _fail(where: str, message: str):
    raise ConfigError(f"{where}: {message}")


def _check_keys(where: str, table, allowed: set[str]) -> None:
    if not isinstance(table, dict):
        _fail(where, f"must be a table, got {type(table).__name__}")
    unknown = sorted(set(table) - allowed)
    if unknown:
        _fail(where, f"unknown key(s) {', '.join(unknown)} (allowed: {', '.join(sorted(allowed))})")


def _integer(where: str, value, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        _fail(where, f"must be an integer, got {value!r}")
    if value < minimum:
        _fail(where, f"must be >= {minimum}, got {value}")
    return value


def _participant(where: str, table: dict, base: Path) -> Participant:
    _check_keys(where, table, _PARTICIPANT_KEYS)
    name = table.get("name")
    if not isinstance(name, str) or not name.strip():
        _fail(where, "needs a name (a non-empty string)")
    where = f"{where} ({name!r})"
    if name == NOBODY or " v " in name:
        _fail(where, f"the name {name!r} is reserved or ambiguous")
    sources = [key for key in ("policy", "checkpoint", "learned", "remote") if key in table]
    if len(sources) != 1:
        _fail(
            where,
            "needs exactly one of policy = NAME, checkpoint = PATH, learned = NAME, remote = true"
            + (f" (got {', '.join(sources)})" if sources else ""),
        )
    kind = sources[0]
    value = table[kind]
    if kind == "remote":
        if value is True:
            value = name
        if not isinstance(value, str) or not value:
            _fail(where, "remote must be true or the agent's name")
        kind_name, source = "remote", value
    else:
        if not isinstance(value, str) or not value:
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
    roles = table.get("roles")
    if isinstance(roles, str):
        roles = [roles]
    if not isinstance(roles, list) or not roles or any(role not in ROLES for role in roles):
        _fail(where, f"roles must be a non-empty list of {' / '.join(ROLES)}, got {roles!r}")
    timeouts = {}
    for key in ("join_timeout", "action_timeout"):
        if key in table:
            value = table[key]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
                _fail(where, f"{key} must be a positive number of seconds, got {value!r}")
            timeouts[key] = float(value)
    return Participant(name=name, kind=kind_name, source=source, roles=tuple(dict.fromkeys(roles)), **timeouts)


def from_mapping(data: dict, base: Path, source: Path | None = None) -> Tournament:
    """Build and validate a tournament from parsed TOML; ``base`` resolves relative paths."""
    label = str(source) if source else "tournament"
    _check_keys(label, data, _TOP)
    head = data.get("tournament")
    if head is None:
        _fail(label, "missing the [tournament] table (name, seed, trials)")
    _check_keys(f"{label} [tournament]", head, _TOURNAMENT_KEYS)
    name = head.get("name")
    if not isinstance(name, str) or not name.strip():
        _fail(f"{label} [tournament]", "needs a name (a non-empty string)")
    seed = _integer(f"{label} [tournament] seed", head.get("seed", 0), 0)
    trials = _integer(f"{label} [tournament] trials", head.get("trials", 100), 1)
    match_logs = head.get("match_logs", True)
    if not isinstance(match_logs, bool):
        _fail(f"{label} [tournament] match_logs", f"must be true or false, got {match_logs!r}")
    store = head.get("store", f"{name}.sqlite")
    if not isinstance(store, str) or not store:
        _fail(f"{label} [tournament] store", "must be a path")
    store_path = Path(os.path.normpath(Path(store) if Path(store).is_absolute() else base / store))

    hfo_table = dict(data.get("hfo", {}))
    for key in ("trials", "seed"):
        if key in hfo_table:
            _fail(f"{label} [hfo]", f"{key} is set in [tournament], not [hfo]")
    try:
        hfo = HFOConfig.from_mapping(hfo_table).replace(trials=trials, seed=seed)
        server = ServerParams.from_mapping(data.get("server", {}))
    except ConfigError as error:
        _fail(label, str(error))

    execution_table = data.get("execution", {})
    _check_keys(f"{label} [execution]", execution_table, {f.name for f in dataclasses.fields(Execution)})
    execution = Execution(**execution_table)
    if execution.backend not in BACKENDS:
        _fail(f"{label} [execution] backend", f"must be one of {', '.join(BACKENDS)}, got {execution.backend!r}")
    _integer(f"{label} [execution] workers", execution.workers, 0)
    _integer(f"{label} [execution] batch", execution.batch, 1)
    if not isinstance(execution.ray_address, str):
        _fail(f"{label} [execution] ray_address", "must be a string")

    remote = {"server": "touchline", "listen": ["tcp/127.0.0.1:7450"], **data.get("remote", {})}
    _check_keys(f"{label} [remote]", remote, _REMOTE_KEYS)
    if isinstance(remote["listen"], str):
        remote["listen"] = [remote["listen"]]
    if not isinstance(remote["server"], str) or not all(isinstance(e, str) and "/" in e for e in remote["listen"]):
        _fail(
            f"{label} [remote]", "server must be a name and listen a list of zenoh endpoints like 'tcp/127.0.0.1:7450'"
        )

    learned_table = data.get("learned", {})
    _check_keys(f"{label} [learned]", learned_table, _LEARNED_KEYS)
    learned = {}
    if "cache" in learned_table:
        cache = learned_table["cache"]
        if not isinstance(cache, str) or not cache:
            _fail(f"{label} [learned] cache", "must be a directory path")
        learned["cache"] = str(Path(cache) if Path(cache).is_absolute() else (base / cache).resolve())
    for key in ("samples", "seed"):
        if key in learned_table:
            learned[key] = _integer(f"{label} [learned] {key}", learned_table[key], 100 if key == "samples" else 0)

    tables = data.get("participant")
    if not isinstance(tables, list) or not tables:
        _fail(label, "needs at least one [[participant]] table")
    participants = [_participant(f"{label} participant {i + 1}", t, base) for i, t in enumerate(tables)]
    names = [p.name for p in participants]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        _fail(label, f"participant name(s) used twice: {', '.join(duplicates)}")

    seats = {"offense": hfo.offense, "defense": hfo.defense}
    lineups = [
        Lineup(p.name, role, (p.name,) * seats[role]) for p in participants for role in p.roles if seats[role] > 0
    ]
    by_name = {p.name: p for p in participants}
    for i, table in enumerate(data.get("lineup", [])):
        where = f"{label} lineup {i + 1}"
        _check_keys(where, table, _LINEUP_KEYS)
        lineup_name, side, members = table.get("name"), table.get("side"), table.get("members")
        if not isinstance(lineup_name, str) or not lineup_name:
            _fail(where, "needs a name")
        if side not in ROLES:
            _fail(where, f"side must be one of {' / '.join(ROLES)}, got {side!r}")
        if not isinstance(members, list) or len(members) != seats[side]:
            _fail(where, f"members must list {seats[side]} participant(s), one per {side} seat, got {members!r}")
        for member in members:
            if member not in by_name:
                _fail(where, f"unknown participant {member!r}")
        if any(lu.name == lineup_name and lu.side == side for lu in lineups):
            _fail(where, f"line-up name {lineup_name!r} is already used on {side}")
        lineups.append(Lineup(lineup_name, side, tuple(members)))
    for side in ROLES:
        if seats[side] and not any(lu.side == side for lu in lineups):
            _fail(label, f'{hfo.offense}v{hfo.defense} needs at least one {side} participant (roles = ["{side}"])')
    return Tournament(
        name=name,
        seed=seed,
        trials=trials,
        hfo=hfo,
        server=server,
        participants=tuple(participants),
        lineups=tuple(lineups),
        execution=execution,
        store=store_path,
        match_logs=match_logs,
        remote=remote,
        source=source,
        learned=learned,
    )


def load(path: str | os.PathLike) -> Tournament:
    """Read and validate a tournament file; every problem raises ``ConfigError`` naming it."""
    path = Path(path)
    return from_mapping(load_toml(path), path.resolve().parent, source=path)


__all__ = ["Execution", "Lineup", "NOBODY", "Pairing", "Participant", "Tournament", "from_mapping", "load"]
