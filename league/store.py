"""The results store: one SQLite file per tournament run, the single source for reports.

The schema (version ``SCHEMA_VERSION``, kept in ``meta``) is documented in docs/LEAGUE.md. Every
batch of trials is committed in one transaction, and a trial's key is (pairing, trial), so a run
killed at any moment and resumed neither loses nor double-counts a trial. A damaged file (SQLite's
``DatabaseError``, e.g. a corrupt page) is reported as a ``ConfigError`` naming the store.
"""

from __future__ import annotations

import functools
import hashlib
import json
import sqlite3
import time
from pathlib import Path

from sim.params import ConfigError

SCHEMA_VERSION = 1

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (
    key   TEXT PRIMARY KEY,
    value TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS tournaments (
    id            INTEGER PRIMARY KEY,
    name          TEXT NOT NULL UNIQUE,
    spec          TEXT NOT NULL,          -- the tournament's fingerprint, JSON
    spec_hash     TEXT NOT NULL,          -- SHA-256 of spec: resuming requires it unchanged
    seed          INTEGER NOT NULL,
    trials        INTEGER NOT NULL,       -- trials per pairing
    source        TEXT,                   -- the tournament file
    log_dir       TEXT,                   -- match logs, relative to the store's folder
    started_at    REAL NOT NULL,
    finished_at   REAL
);
CREATE TABLE IF NOT EXISTS participants (
    id              INTEGER PRIMARY KEY,
    tournament_id   INTEGER NOT NULL REFERENCES tournaments(id),
    name            TEXT NOT NULL,
    kind            TEXT NOT NULL,        -- builtin | checkpoint | learned | remote
    source          TEXT NOT NULL,
    checkpoint_hash TEXT,                 -- SHA-256 of the checkpoint file, when there is one
    roles           TEXT NOT NULL,        -- JSON list
    UNIQUE (tournament_id, name)
);
CREATE TABLE IF NOT EXISTS pairings (
    id              INTEGER PRIMARY KEY,
    tournament_id   INTEGER NOT NULL REFERENCES tournaments(id),
    offense         TEXT NOT NULL,        -- line-up names
    defense         TEXT NOT NULL,
    offense_members TEXT NOT NULL,        -- JSON list of participant names, one per seat
    defense_members TEXT NOT NULL,
    status          TEXT NOT NULL DEFAULT 'PENDING',  -- PENDING | DONE | ERROR | TIMEOUT
    detail          TEXT,
    UNIQUE (tournament_id, offense, defense)
);
CREATE TABLE IF NOT EXISTS trials (
    pairing_id      INTEGER NOT NULL REFERENCES pairings(id),
    trial           INTEGER NOT NULL,
    seed            INTEGER NOT NULL,
    outcome         TEXT NOT NULL,        -- GOAL | CAPTURED_BY_DEFENSE | OUT_OF_BOUNDS | OUT_OF_TIME
    cycles          INTEGER NOT NULL,
    scorer_team     TEXT,
    scorer_unum     INTEGER,
    last_touch_team TEXT,
    last_touch_unum INTEGER,
    invalid_actions INTEGER NOT NULL DEFAULT 0,
    match_log       TEXT,                 -- "path/relative/to/store.npz#trial", or NULL
    PRIMARY KEY (pairing_id, trial)
);
CREATE TABLE IF NOT EXISTS agent_statuses (
    id          INTEGER PRIMARY KEY,
    pairing_id  INTEGER NOT NULL REFERENCES pairings(id),
    participant TEXT NOT NULL,
    seat        INTEGER,                  -- seat index (offense first), NULL for the whole line-up
    trial       INTEGER,                  -- NULL when it concerns the pairing
    status      TEXT NOT NULL,            -- TIMEOUT | ERROR | INVALID
    detail      TEXT,
    recorded_at REAL NOT NULL
);
"""

STATUSES = ("TIMEOUT", "ERROR", "INVALID")


def damaged(path: Path, error: sqlite3.DatabaseError) -> ConfigError:
    return ConfigError(
        f"{path}: the results store is damaged ({error}); restore a copy of it, or start again with a new store"
    )


def _guarded(method):
    """``method`` of a ``Store`` with SQLite's errors on a damaged file turned into a ``ConfigError``
    (constraint violations are programming errors and stay what they are)."""

    @functools.wraps(method)
    def guarded(self, *args, **kwargs):
        try:
            return method(self, *args, **kwargs)
        except sqlite3.IntegrityError:
            raise
        except sqlite3.DatabaseError as error:
            raise damaged(self.path, error) from error

    return guarded


def file_hash(path: str | Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


class Store:
    """An open results store. Writes are transactional (one ``with store.transaction()`` per batch)."""

    def __init__(self, path: str | Path, *, create: bool = False):
        self.path = Path(path)
        if not create and not self.path.exists():
            raise ConfigError(f"{self.path}: no such results store")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self.db = sqlite3.connect(self.path, isolation_level=None, timeout=30.0)
            self.db.execute("PRAGMA journal_mode=WAL")
            self.db.execute("PRAGMA synchronous=NORMAL")
            self.db.execute("PRAGMA foreign_keys=ON")
            if create:
                self.db.executescript(SCHEMA)
                self.db.execute("INSERT OR IGNORE INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))
            row = self.db.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()
        except sqlite3.DatabaseError as error:
            raise ConfigError(f"{self.path}: not a Touchline results store ({error})") from error
        if row is None or int(row[0]) != SCHEMA_VERSION:
            raise ConfigError(
                f"{self.path}: results schema version {row[0] if row else None}; this Touchline "
                f"reads version {SCHEMA_VERSION}"
            )
        self.db.row_factory = sqlite3.Row

    def close(self) -> None:
        self.db.close()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def transaction(self):
        return _Transaction(self)

    # -- tournaments -------------------------------------------------------------------------------
    @_guarded
    def tournament(self, name: str | None = None) -> sqlite3.Row | None:
        if name is None:
            rows = self.db.execute("SELECT * FROM tournaments ORDER BY id").fetchall()
            return rows[-1] if rows else None
        return self.db.execute("SELECT * FROM tournaments WHERE name = ?", (name,)).fetchone()

    @_guarded
    def create_tournament(self, tournament, participant_hashes: dict[str, str | None], log_dir: str) -> int:
        with self.transaction():
            cursor = self.db.execute(
                "INSERT INTO tournaments (name, spec, spec_hash, seed, trials, source, log_dir, started_at) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                (
                    tournament.name,
                    json.dumps(tournament.fingerprint(), sort_keys=True),
                    tournament.fingerprint_hash(),
                    tournament.seed,
                    tournament.trials,
                    str(tournament.source) if tournament.source else None,
                    log_dir,
                    time.time(),
                ),
            )
            tournament_id = cursor.lastrowid
            for p in tournament.participants:
                self.db.execute(
                    "INSERT INTO participants (tournament_id, name, kind, source, checkpoint_hash, roles) "
                    "VALUES (?, ?, ?, ?, ?, ?)",
                    (tournament_id, p.name, p.kind, p.source, participant_hashes.get(p.name), json.dumps(p.roles)),
                )
            for pairing in tournament.pairings():
                self.db.execute(
                    "INSERT INTO pairings (tournament_id, offense, defense, offense_members, defense_members) "
                    "VALUES (?, ?, ?, ?, ?)",
                    (
                        tournament_id,
                        pairing.offense.name,
                        pairing.defense.name,
                        json.dumps(pairing.offense.members),
                        json.dumps(pairing.defense.members),
                    ),
                )
        return tournament_id

    @_guarded
    def finish_tournament(self, tournament_id: int) -> None:
        with self.transaction():
            self.db.execute("UPDATE tournaments SET finished_at = ? WHERE id = ?", (time.time(), tournament_id))

    @_guarded
    def participants(self, tournament_id: int) -> list[sqlite3.Row]:
        return self.db.execute(
            "SELECT * FROM participants WHERE tournament_id = ? ORDER BY id", (tournament_id,)
        ).fetchall()

    @_guarded
    def pairings(self, tournament_id: int) -> list[sqlite3.Row]:
        return self.db.execute(
            "SELECT * FROM pairings WHERE tournament_id = ? ORDER BY id", (tournament_id,)
        ).fetchall()

    @_guarded
    def done_trials(self, pairing_id: int) -> set[int]:
        return {row[0] for row in self.db.execute("SELECT trial FROM trials WHERE pairing_id = ?", (pairing_id,))}

    @_guarded
    def trials(self, tournament_id: int) -> list[sqlite3.Row]:
        return self.db.execute(
            "SELECT t.*, p.offense, p.defense FROM trials t JOIN pairings p ON p.id = t.pairing_id "
            "WHERE p.tournament_id = ? ORDER BY t.pairing_id, t.trial",
            (tournament_id,),
        ).fetchall()

    @_guarded
    def statuses(self, tournament_id: int) -> list[sqlite3.Row]:
        return self.db.execute(
            "SELECT s.*, p.offense, p.defense FROM agent_statuses s JOIN pairings p ON p.id = s.pairing_id "
            "WHERE p.tournament_id = ? ORDER BY s.id",
            (tournament_id,),
        ).fetchall()

    # -- writes (call inside a transaction) ---------------------------------------------------------
    @_guarded
    def add_trials(self, pairing_id: int, rows: list[dict]) -> int:
        """Insert trial rows; a (pairing, trial) already stored is left as it is. Returns rows added."""
        added = 0
        for row in rows:
            scorer = row.get("scorer") or (None, None)
            touch = row.get("last_touch") or (None, None)
            cursor = self.db.execute(
                "INSERT INTO trials (pairing_id, trial, seed, outcome, cycles, scorer_team, scorer_unum, "
                "last_touch_team, last_touch_unum, invalid_actions, match_log) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) "
                "ON CONFLICT (pairing_id, trial) DO NOTHING",
                (
                    pairing_id,
                    row["trial"],
                    row["seed"],
                    row["outcome"],
                    row["cycles"],
                    scorer[0],
                    scorer[1],
                    touch[0],
                    touch[1],
                    row.get("invalid_actions", 0),
                    row.get("match_log"),
                ),
            )
            added += cursor.rowcount
        return added

    @_guarded
    def add_status(
        self,
        pairing_id: int,
        participant: str,
        status: str,
        detail: str,
        *,
        seat: int | None = None,
        trial: int | None = None,
    ) -> None:
        if status not in STATUSES:
            raise ValueError(f"status must be one of {STATUSES}, got {status!r}")
        self.db.execute(
            "INSERT INTO agent_statuses (pairing_id, participant, seat, trial, status, detail, "
            "recorded_at) VALUES (?, ?, ?, ?, ?, ?, ?)",
            (pairing_id, participant, seat, trial, status, detail, time.time()),
        )

    @_guarded
    def set_pairing_status(self, pairing_id: int, status: str, detail: str | None = None) -> None:
        self.db.execute("UPDATE pairings SET status = ?, detail = ? WHERE id = ?", (status, detail, pairing_id))


class _Transaction:
    def __init__(self, store: Store):
        self.store, self.db = store, store.db

    @_guarded
    def __enter__(self):
        self.db.execute("BEGIN IMMEDIATE")
        return self.db

    @_guarded
    def __exit__(self, kind, value, traceback):
        self.db.execute("COMMIT" if kind is None else "ROLLBACK")
        return False

    @property
    def path(self) -> Path:
        return self.store.path


__all__ = ["SCHEMA", "SCHEMA_VERSION", "STATUSES", "Store", "file_hash"]
