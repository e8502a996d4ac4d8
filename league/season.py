"""League seasons: teams that meet in full matches, home and away, into a league table.

A season file is TOML::

    [season]
    name = "ladder"           # names the season in its store and report
    seed = 1                  # fixture k is seeded trial_seed(seed, k)
    teams = ["formation", "formation-weak", "formation-strong", "chasers"]   # teachers.teams.TEAMS,
                                    # or a learned team's checkpoint: "../runs/teams/formation_mlp.pt"
    legs = 2                  # 2: home and away (the home team plays on the left), 1: single round robin
    store = "ladder.sqlite"   # relative to this file (default: <name>.sqlite)
    match_logs = false        # keep every match as a log in <store>_logs/ (sim.match_log; touchline replay)
    workers = 2               # processes playing matches at once (0: one per core)

    [match]                   # sim.match.MatchRules fields (times in cycles)
    half_time = 3000
    nr_extra_halfs = 0

The store is a SQLite file with one row per fixture; each match is committed when it ends, so a
season killed at any moment and resumed (``--resume``) plays only the fixtures not yet stored and
gives the same table (a fixture's match depends on its seed alone). The table orders teams by
points (3 a win, 1 a draw), then goal difference, then goals scored; the ratings are
Bradley-Terry strengths with a draw as half a win (``league.stats.match_ratings``), with bootstrap
intervals over the matches.
"""

from __future__ import annotations

import importlib
import json
import os
import sqlite3
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field, fields
from pathlib import Path

from sim.config import ConfigError, check_ranges, load_toml, ranged
from sim.config import from_mapping as load_mapping
from sim.match import MatchRules
from sim.trial import trial_seed

SCHEMA_VERSION = 1
SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS seasons (
    id          INTEGER PRIMARY KEY,
    name        TEXT NOT NULL UNIQUE,
    spec        TEXT NOT NULL,           -- the season file's settings, JSON: resuming requires them unchanged
    started_at  REAL NOT NULL,
    finished_at REAL
);
CREATE TABLE IF NOT EXISTS fixtures (
    season_id   INTEGER NOT NULL REFERENCES seasons(id),
    fixture     INTEGER NOT NULL,        -- its number in the schedule
    home        TEXT NOT NULL,           -- plays on the left
    away        TEXT NOT NULL,
    seed        INTEGER NOT NULL,
    home_goals  INTEGER,
    away_goals  INTEGER,
    cycles      INTEGER,
    seconds     REAL,
    invalid     INTEGER,                 -- commands the two teams sent that had to be changed
    status      TEXT NOT NULL DEFAULT 'PENDING',   -- PENDING | DONE | ERROR
    detail      TEXT,
    match_log   TEXT,                    -- the match's log in the season's log folder, or NULL
    PRIMARY KEY (season_id, fixture)
);
"""


@dataclass(frozen=True)
class SeasonSpec:
    name: str = "season"
    seed: int = ranged(1, ">= 0")
    teams: tuple[str, ...] = ("formation", "formation-weak")
    legs: int = ranged(2, "[1, 2]")
    store: str = ""
    match_logs: bool = False
    workers: int = ranged(1, ">= 0")

    def __post_init__(self):
        problems = check_ranges(self)
        if len(set(self.teams)) != len(self.teams) or len(self.teams) < 2:
            problems.append(f"teams: at least two different teams, got {list(self.teams)}")
        if problems:
            raise ConfigError("[season] " + "; ".join(problems))


@dataclass
class Season:
    spec: SeasonSpec
    rules: MatchRules
    source: Path | None = None
    fixtures: list[tuple[int, str, str, int]] = field(default_factory=list)  #: (number, home, away, seed)

    def __post_init__(self):
        from teachers.teams import TEAMS

        base = self.source.parent if self.source else Path.cwd()
        #: each team's name in the table -> what ``make_team`` loads: a built-in name, or a learned
        #: team's checkpoint (``agents.match_team``), named by its file's stem
        self.sources: dict[str, str] = {}
        unknown = []
        for team in self.spec.teams:
            if team.endswith(".pt"):
                path = Path(team) if Path(team).is_absolute() else base / team
                if not path.exists():
                    unknown.append(team)
                self.sources[Path(team).stem] = str(path)
            elif team in TEAMS:
                self.sources[team] = team
            else:
                unknown.append(team)
        if unknown:
            raise ConfigError(
                f"[season] teams: unknown {unknown}; teams: {', '.join(TEAMS)}, or a learned team's .pt checkpoint"
            )
        if len(self.sources) != len(self.spec.teams):
            raise ConfigError(f"[season] teams: two teams share a name: {list(self.spec.teams)}")
        self.fixtures = schedule(list(self.sources), self.spec.legs, self.spec.seed)

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def store(self) -> Path:
        base = self.source.parent if self.source else Path.cwd()
        return base / (self.spec.store or f"{self.spec.name}.sqlite")

    @property
    def log_dir(self) -> Path:
        return self.store.with_name(self.store.stem + "_logs")

    def fingerprint(self) -> dict:
        spec = {f.name: getattr(self.spec, f.name) for f in fields(self.spec) if f.name not in ("workers", "store")}
        return {"season": spec, "match": {f.name: getattr(self.rules, f.name) for f in fields(self.rules)}}


def schedule(teams, legs: int, seed: int) -> list[tuple[int, str, str, int]]:
    """A round robin by the circle method: every pair meets once per leg, the second leg with home
    and away swapped; each team plays at most once a round."""
    names = list(teams) + ([None] if len(teams) % 2 else [])
    rounds = []
    for number in range(len(names) - 1):
        pairs = [(names[i], names[-1 - i]) for i in range(len(names) // 2)]
        if number % 2:  # the circle's fixed team alternates home and away
            pairs[0] = pairs[0][::-1]
        rounds.append([pair for pair in pairs if None not in pair])
        names = [names[0], names[-1], *names[1:-1]]
    games = [pair for round_ in rounds for pair in round_]
    if legs == 2:
        games += [(away, home) for home, away in games]
    return [(k, home, away, trial_seed(seed, k)) for k, (home, away) in enumerate(games)]


def load(path: str | Path) -> Season:
    path = Path(path)
    data = load_toml(path, tables=("season", "match"))
    spec = load_mapping(SeasonSpec, data.get("season", {}), f"{path} [season]")
    # a league match ends at full time: no extra halves unless the file asks for them
    rules = load_mapping(MatchRules, {"nr_extra_halfs": 0, **data.get("match", {})}, f"{path} [match]")
    return Season(spec, rules, source=path)


# -- the store -----------------------------------------------------------------------------------------
class SeasonStore:
    """The SQLite file of a season's fixtures (schema above, docs/MATCHES.md)."""

    def __init__(self, path: Path, *, create: bool = False):
        self.path = Path(path)
        if not create and not self.path.exists():
            raise ConfigError(f"{self.path}: no such season store")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self.db = sqlite3.connect(self.path, isolation_level=None, timeout=30.0)
            self.db.execute("PRAGMA journal_mode=WAL")
            if create:
                self.db.executescript(SCHEMA)
                self.db.execute("INSERT OR IGNORE INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))
            row = self.db.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()
        except sqlite3.DatabaseError as error:
            raise ConfigError(f"{self.path}: not a Touchline season store ({error})") from error
        if row is None or int(row[0]) != SCHEMA_VERSION:
            raise ConfigError(f"{self.path}: season store version {row[0] if row else None}, expected {SCHEMA_VERSION}")
        self.db.row_factory = sqlite3.Row

    def close(self) -> None:
        self.db.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def season(self, season: Season, *, resume: bool) -> int:
        spec = json.dumps(season.fingerprint(), sort_keys=True)
        try:
            row = self.db.execute("SELECT * FROM seasons WHERE name = ?", (season.name,)).fetchone()
            if row is not None:
                if not resume:
                    raise ConfigError(
                        f"{self.path} already holds season {season.name!r}: add --resume to finish it, "
                        "or use a new store"
                    )
                if row["spec"] != spec:
                    raise ConfigError(
                        f"{self.path}: season {season.name!r} was stored with other settings; cannot resume"
                    )
                return int(row["id"])
            self.db.execute("BEGIN IMMEDIATE")
            cursor = self.db.execute(
                "INSERT INTO seasons (name, spec, started_at) VALUES (?, ?, ?)", (season.name, spec, time.time())
            )
            season_id = int(cursor.lastrowid)
            self.db.executemany(
                "INSERT INTO fixtures (season_id, fixture, home, away, seed) VALUES (?, ?, ?, ?, ?)",
                [(season_id, k, home, away, seed) for k, home, away, seed in season.fixtures],
            )
            self.db.execute("COMMIT")
            return season_id
        except sqlite3.DatabaseError as error:
            raise ConfigError(f"{self.path}: the season store is damaged ({error})") from error

    def fixtures(self, season_id: int) -> list[sqlite3.Row]:
        try:
            return self.db.execute(
                "SELECT * FROM fixtures WHERE season_id = ? ORDER BY fixture", (season_id,)
            ).fetchall()
        except sqlite3.DatabaseError as error:
            raise ConfigError(f"{self.path}: the season store is damaged ({error})") from error

    def record(self, season_id: int, fixture: int, result: dict) -> None:
        self.db.execute("BEGIN IMMEDIATE")
        self.db.execute(
            "UPDATE fixtures SET home_goals = ?, away_goals = ?, cycles = ?, seconds = ?, invalid = ?, status = ?, "
            "detail = ?, match_log = ? WHERE season_id = ? AND fixture = ?",
            (
                result.get("home_goals"),
                result.get("away_goals"),
                result.get("cycles"),
                result.get("seconds"),
                result.get("invalid"),
                result["status"],
                result.get("detail"),
                result.get("match_log"),
                season_id,
                fixture,
            ),
        )
        self.db.execute("COMMIT")

    def finish(self, season_id: int) -> None:
        self.db.execute("UPDATE seasons SET finished_at = ? WHERE id = ?", (time.time(), season_id))


# -- playing ---------------------------------------------------------------------------------------------
def make_team(source: str):
    """The one way a command turns a team's name into a team: a built-in name (``teachers.teams.TEAMS``),
    a learned team's checkpoint path (``.pt``, ``agents.match_team``) or ``module:Class`` (any class
    whose objects have ``reset`` and ``act(views)``). ``ConfigError`` names what cannot be loaded."""
    if source.endswith(".pt"):
        from agents.match_team import LearnedTeam

        return LearnedTeam(source, name=Path(source).stem)
    if ":" in source:
        module_name, _, class_name = source.partition(":")
        try:
            return getattr(importlib.import_module(module_name), class_name)()
        except (ImportError, AttributeError) as error:
            raise ConfigError(f"cannot load team {source!r}: {error}") from None
    from teachers.teams import TEAMS

    if source not in TEAMS:
        raise ConfigError(
            f"unknown team {source!r}; teams: {', '.join(TEAMS)}, or a learned team's .pt checkpoint, or module:Class"
        )
    return TEAMS[source]()


def play_fixture(home: str, away: str, seed: int, rules: MatchRules, log_path: str | None = None) -> dict:
    """One fixture's match (in a worker process): the home team on the left; ``home`` and
    ``away`` as ``make_team`` takes them."""
    from sim import match_log

    try:
        record, log = match_log.play_logged_match(make_team(home), make_team(away), rules=rules, seed=seed)
        if log_path is not None:
            match_log.write(log_path, log)
    except Exception as error:  # a team that breaks the engine: the fixture is marked, the season goes on
        return {"status": "ERROR", "detail": f"{type(error).__name__}: {error}"}
    return {
        "status": "DONE",
        "home_goals": record.score[0],
        "away_goals": record.score[1],
        "cycles": record.cycles,
        "seconds": record.seconds,
        "invalid": sum(record.invalid),
        "match_log": None if log_path is None else str(Path(log_path).name),
    }


@dataclass
class SeasonSummary:
    store: Path
    played: int
    total: int
    seconds: float
    errors: list[str]


def run_season(season: Season, *, resume: bool = False, workers: int | None = None, progress=None) -> SeasonSummary:
    """Play every fixture not yet stored and commit each as it ends."""
    start = time.perf_counter()
    with SeasonStore(season.store, create=True) as store:
        season_id = store.season(season, resume=resume)
        pending = [row for row in store.fixtures(season_id) if row["status"] != "DONE"]
        if season.spec.match_logs:
            season.log_dir.mkdir(parents=True, exist_ok=True)

        def log_path(row) -> str | None:
            if not season.spec.match_logs:
                return None
            return str(season.log_dir / f"{row['fixture']:03d}_{row['home']}_v_{row['away']}.npz")

        count = workers if workers is not None else season.spec.workers
        count = count or os.cpu_count() or 1
        errors = []
        played = 0
        if count <= 1 or len(pending) <= 1:
            for row in pending:
                result = play_fixture(
                    season.sources[row["home"]], season.sources[row["away"]], row["seed"], season.rules, log_path(row)
                )
                store.record(season_id, row["fixture"], result)
                played += 1
                if progress:
                    progress(row, result)
        else:
            with ProcessPoolExecutor(max_workers=min(count, len(pending))) as pool:
                futures = {
                    pool.submit(
                        play_fixture,
                        season.sources[row["home"]],
                        season.sources[row["away"]],
                        row["seed"],
                        season.rules,
                        log_path(row),
                    ): row
                    for row in pending
                }
                for future in as_completed(futures):
                    row = futures[future]
                    try:
                        result = future.result()
                    except Exception as error:  # a worker that died
                        result = {"status": "ERROR", "detail": f"{type(error).__name__}: {error}"}
                    store.record(season_id, row["fixture"], result)
                    played += 1
                    if progress:
                        progress(row, result)
        rows = store.fixtures(season_id)
        errors = [f"{r['home']} v {r['away']}: {r['detail']}" for r in rows if r["status"] == "ERROR"]
        if all(r["status"] == "DONE" for r in rows):
            store.finish(season_id)
        return SeasonSummary(season.store, played, len(rows), time.perf_counter() - start, errors)


# -- the table -------------------------------------------------------------------------------------------
def table(rows) -> list[dict]:
    """The league table from stored fixtures: played, won, drawn, lost, goals for and against, goal
    difference, points; ordered by points, goal difference, goals for, then name."""
    teams: dict[str, dict] = {}

    def entry(name):
        return teams.setdefault(name, {"team": name, "P": 0, "W": 0, "D": 0, "L": 0, "GF": 0, "GA": 0})

    for row in rows:
        home, away = entry(row["home"]), entry(row["away"])
        if row["status"] != "DONE":
            continue
        hg, ag = row["home_goals"], row["away_goals"]
        for mine, goals_for, goals_against in ((home, hg, ag), (away, ag, hg)):
            mine["P"] += 1
            mine["GF"] += goals_for
            mine["GA"] += goals_against
            mine["W" if goals_for > goals_against else "D" if goals_for == goals_against else "L"] += 1
    for entry_ in teams.values():
        entry_["GD"] = entry_["GF"] - entry_["GA"]
        entry_["Pts"] = 3 * entry_["W"] + entry_["D"]
    return sorted(teams.values(), key=lambda e: (-e["Pts"], -e["GD"], -e["GF"], e["team"]))


def format_table(entries: list[dict], ratings: dict | None = None) -> str:
    header = f"{'#':>2} {'team':<20} {'P':>3} {'W':>3} {'D':>3} {'L':>3} {'GF':>4} {'GA':>4} {'GD':>4} {'Pts':>4}"
    if ratings:
        header += "   rating [95% interval]"
    lines = [header, "-" * len(header)]
    for k, e in enumerate(entries, 1):
        line = (
            f"{k:>2} {e['team']:<20} {e['P']:>3} {e['W']:>3} {e['D']:>3} {e['L']:>3} {e['GF']:>4} {e['GA']:>4} "
            f"{e['GD']:>+4} {e['Pts']:>4}"
        )
        if ratings and e["team"] in ratings:
            r = ratings[e["team"]]
            line += f"   {r['rating']:+6.2f} [{r['low']:+.2f}, {r['high']:+.2f}]"
        lines.append(line)
    return "\n".join(lines)


def results(store_path: Path, name: str | None = None) -> tuple[list[sqlite3.Row], str]:
    with SeasonStore(store_path) as store:
        if name is None:
            row = store.db.execute("SELECT * FROM seasons ORDER BY id DESC").fetchone()
        else:
            row = store.db.execute("SELECT * FROM seasons WHERE name = ?", (name,)).fetchone()
        if row is None:
            raise ConfigError(f"{store_path}: no season {name!r}" if name else f"{store_path}: no season stored")
        return store.fixtures(int(row["id"])), row["name"]


__all__ = ["Season", "SeasonSpec", "SeasonStore", "format_table", "load", "run_season", "schedule", "table"]
