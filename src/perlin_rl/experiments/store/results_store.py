"""The results store of an output dir: one SQLite file (WAL) of runs and their evaluations.

Only the sweep driver writes; a run's records land in one transaction, so a kill never leaves
half a run.
"""

from __future__ import annotations

import sqlite3
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, fields
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from perlin_rl.experiments.store.schema import (
    SCHEMA_KEY,
    SCHEMA_VERSION,
    STATUSES,
    DamagedStoreError,
    check_schema,
)

STORE_NAME = "results.sqlite"

RECORD_KINDS = ("eval", "train")
TABLES = ("meta", "runs", "evaluations")
_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (
    key TEXT PRIMARY KEY,
    value TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS runs (
    run_id TEXT PRIMARY KEY,
    env TEXT NOT NULL,
    suite TEXT NOT NULL,
    noise TEXT NOT NULL,
    seed INTEGER NOT NULL,
    config_json TEXT NOT NULL,
    config_hash TEXT NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('pending', 'running', 'complete', 'failed')),
    started TEXT,
    finished TEXT,
    wall_time REAL,
    error TEXT,
    UNIQUE (env, noise, seed)
);
CREATE TABLE IF NOT EXISTS evaluations (
    run_id TEXT NOT NULL REFERENCES runs (run_id),
    timestep INTEGER NOT NULL,
    kind TEXT NOT NULL CHECK (kind IN ('eval', 'train')),
    return_mean REAL,
    return_std REAL,
    stochastic_return_mean REAL,
    success_rate REAL,
    msj REAL,
    episodes INTEGER NOT NULL,
    PRIMARY KEY (run_id, timestep, kind)
);
"""


@dataclass(frozen=True)
class EvalRecord:
    """One row of the evaluations table.

    For `kind="eval"` the returns are of `episodes` evaluation episodes (deterministic
    policy for `return_mean`/`return_std`, the noisy policy for `stochastic_return_mean`) and
    `msj` is the mean squared jerk of the noisy policy's executed actions. For `kind="train"`
    they are of the training episodes that ended in the rollout that finished at `timestep`,
    and `msj` is that rollout's. Missing values are None (no episode ended; no success signal).

    :param timestep: environment steps of training when recorded
    :param kind: "eval" or "train"
    :param return_mean: mean episodic return
    :param return_std: standard deviation of the episodic returns
    :param stochastic_return_mean: mean return of the noisy policy (eval only)
    :param success_rate: fraction of episodes with `info["is_success"]`, None if the env has none
    :param msj: mean squared jerk of the executed actions
    :param episodes: number of episodes the row averages
    """

    timestep: int
    kind: str
    return_mean: float | None
    return_std: float | None
    stochastic_return_mean: float | None
    success_rate: float | None
    msj: float | None
    episodes: int


_RECORD_COLUMNS = tuple(field.name for field in fields(EvalRecord))


def utc_now() -> str:
    """Return the current UTC time as an ISO 8601 string with seconds."""
    return datetime.now(UTC).isoformat(timespec="seconds")


class ResultsStore:
    """The SQLite results store `DIR/results.sqlite` of an output dir.

    Open it in the driver only. `add_runs` plans runs as pending; `start` marks one running;
    `complete` writes a run's records and its status in one transaction; `fail` records the
    error. Re-adding a planned run is a no-op, so a resumed sweep never duplicates one.

    :param path: the database file; its parent directory is created
    :param readonly: open an existing store for reading only (a report while a sweep runs)
    """

    def __init__(self, path: str | Path, readonly: bool = False) -> None:
        self.path = Path(path)
        if readonly:
            if not self.path.is_file():
                raise ValueError(f"no results store at {str(self.path)!r}")
            # mode=rw (never creating the file) and query_only rather than mode=ro: a read-only
            # connection leaves the WAL's -wal and -shm files behind, while the last
            # read-write connection to close removes them.
            uri = f"{self.path.resolve().as_uri()}?mode=rw"
            self._db = sqlite3.connect(uri, uri=True, isolation_level=None, timeout=30.0)
        else:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            # isolation_level=None: transactions are explicit, one per write.
            self._db = sqlite3.connect(self.path, isolation_level=None, timeout=30.0)
        self._db.row_factory = sqlite3.Row
        try:
            if readonly:
                self._db.execute("PRAGMA query_only = ON")
            tables = self._check_integrity(readonly)
            if tables:
                check_schema(self._db, self.path)
            if not readonly:
                self._db.execute("PRAGMA journal_mode=WAL")
                self._db.execute("PRAGMA foreign_keys=ON")
                self._db.executescript(_SCHEMA)
                if not tables:
                    # An older store gets the key when a sweep plans into it (`plan`).
                    self.set_meta({SCHEMA_KEY: str(SCHEMA_VERSION)})
        except BaseException:
            self._db.close()
            raise

    def _check_integrity(self, readonly: bool) -> set[str]:
        # At opening, so that a damaged file is named as such instead of failing a later query
        # (or a sweep's first write) with a bare SQLite error.
        try:
            problems = [row[0] for row in self._db.execute("PRAGMA quick_check")]
            tables = {row[0] for row in self._db.execute("SELECT name FROM sqlite_master")}
        except sqlite3.DatabaseError as error:
            code = error.sqlite_errorcode & 0xFF  # the primary code of an extended one
            if code not in (sqlite3.SQLITE_CORRUPT, sqlite3.SQLITE_NOTADB):
                raise  # locked, unreadable, out of memory: not damage of the file
            salvageable = code == sqlite3.SQLITE_CORRUPT
            raise DamagedStoreError(self.path, str(error), salvageable) from None
        if problems != ["ok"]:
            # Rows may span lines and start with a "*** in database main ***" heading.
            lines = [line for row in problems for line in row.splitlines()]
            found = [line.strip() for line in lines if line.strip() and not line.startswith("***")]
            found = found or ["quick_check failed"]
            more = len(found) - 1
            extra = f" ({more} more problem{'s' if more > 1 else ''})" if more else ""
            raise DamagedStoreError(self.path, f"{found[0]}{extra}", salvageable=True)
        missing = [name for name in TABLES if name not in tables]
        # A new (or empty) file gets its tables when opened for writing.
        if missing and (readonly or tables):
            if not tables and self.path.stat().st_size == 0:
                raise DamagedStoreError(self.path, "the file is empty (0 bytes)")
            absent = ", ".join(missing)
            raise DamagedStoreError(self.path, f"no table {absent}: not a results store")
        return tables

    @classmethod
    def in_dir(cls, out_dir: str | Path, readonly: bool = False) -> ResultsStore:
        """Open (or create) the store of an output dir.

        :param out_dir: the output dir
        :param readonly: open an existing store for reading only
        :return: the store `out_dir/results.sqlite`
        """
        return cls(Path(out_dir) / STORE_NAME, readonly=readonly)

    def __repr__(self) -> str:
        return f"ResultsStore({str(self.path)!r})"

    def close(self) -> None:
        """Close the connection."""
        self._db.close()

    def __enter__(self) -> ResultsStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _write(self, statements: Iterable[tuple[str, Sequence[Any]]]) -> None:
        try:
            self._db.execute("BEGIN IMMEDIATE")
            for sql, params in statements:
                self._db.execute(sql, params)
            self._db.execute("COMMIT")
        except BaseException:
            if self._db.in_transaction:
                self._db.execute("ROLLBACK")
            raise

    def get_meta(self, key: str) -> str | None:
        """Return a value of the meta table, None when unset.

        :param key: e.g. "sweep_hash"
        """
        row = self._db.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        return None if row is None else row["value"]

    def set_meta(self, values: dict[str, str]) -> None:
        """Set values of the meta table (one transaction).

        :param values: keys and their string values
        """
        sql = (
            "INSERT INTO meta (key, value) VALUES (?, ?) ON CONFLICT (key) DO UPDATE SET value = ?"
        )
        self._write((sql, (key, value, value)) for key, value in values.items())

    def add_runs(self, runs: Iterable[dict[str, Any]]) -> None:
        """Plan runs as pending; runs already in the store are left as they are.

        :param runs: mappings with run_id, env, suite, noise, seed, config_json, config_hash
        """
        sql = (
            "INSERT INTO runs (run_id, env, suite, noise, seed, config_json, config_hash, status)"
            " VALUES (:run_id, :env, :suite, :noise, :seed, :config_json, :config_hash, 'pending')"
            " ON CONFLICT (run_id) DO NOTHING"
        )
        self._write((sql, run) for run in runs)

    def start(self, run_id: str) -> None:
        """Mark a run running, with its start time.

        :param run_id: the run
        """
        sql = (
            "UPDATE runs SET status = 'running', started = ?, finished = NULL, wall_time = NULL,"
            " error = NULL WHERE run_id = ?"
        )
        self._write([(sql, (utc_now(), run_id))])

    def reset(self, run_ids: Iterable[str]) -> None:
        """Put interrupted runs back to pending.

        :param run_ids: the runs
        """
        sql = "UPDATE runs SET status = 'pending' WHERE run_id = ? AND status = 'running'"
        self._write((sql, (run_id,)) for run_id in run_ids)

    def complete(self, run_id: str, records: Sequence[EvalRecord], wall_time: float) -> None:
        """Write a finished run's records and mark it complete, all in one transaction.

        :param run_id: the run
        :param records: its evaluation and training records
        :param wall_time: seconds the run took
        """
        columns = ", ".join(_RECORD_COLUMNS)
        marks = ", ".join("?" for _ in _RECORD_COLUMNS)
        insert = f"INSERT INTO evaluations (run_id, {columns}) VALUES (?, {marks})"
        rows = [(run_id, *(getattr(record, c) for c in _RECORD_COLUMNS)) for record in records]
        update = (
            "UPDATE runs SET status = 'complete', finished = ?, wall_time = ?, error = NULL"
            " WHERE run_id = ?"
        )
        self._write(
            [
                # Completing a run again (after a manual reset) replaces, never adds, records.
                ("DELETE FROM evaluations WHERE run_id = ?", (run_id,)),
                *((insert, row) for row in rows),
                (update, (utc_now(), wall_time, run_id)),
            ]
        )

    def fail(self, run_id: str, error: str, wall_time: float | None) -> None:
        """Mark a run failed with its error.

        :param run_id: the run
        :param error: the error text (a traceback)
        :param wall_time: seconds until it failed, None if unknown
        """
        sql = (
            "UPDATE runs SET status = 'failed', finished = ?, wall_time = ?, error = ?"
            " WHERE run_id = ?"
        )
        self._write([(sql, (utc_now(), wall_time, error, run_id))])

    def runs(self, status: str | Sequence[str] | None = None) -> list[dict[str, Any]]:
        """Return runs as dicts, in planning order.

        :param status: only runs with this status (or one of these), None = every run
        """
        statuses = (status,) if isinstance(status, str) else status
        sql, params = "SELECT * FROM runs", ()
        if statuses is not None:
            sql += f" WHERE status IN ({', '.join('?' for _ in statuses)})"
            params = tuple(statuses)
        return [dict(row) for row in self._db.execute(sql + " ORDER BY rowid", params)]

    def records(self, run_id: str | None = None) -> list[dict[str, Any]]:
        """Return evaluation rows as dicts with their run_id, by run then kind then timestep.

        :param run_id: one run's rows, None = every run's
        """
        sql, params = "SELECT * FROM evaluations", ()
        if run_id is not None:
            sql, params = sql + " WHERE run_id = ?", (run_id,)
        order = " ORDER BY run_id, kind, timestep"
        return [dict(row) for row in self._db.execute(sql + order, params)]

    def counts(self) -> dict[str, int]:
        """Return the number of runs per status (every status, zeros included)."""
        rows = self._db.execute("SELECT status, COUNT(*) AS n FROM runs GROUP BY status")
        found = {row["status"]: row["n"] for row in rows}
        return {status: found.get(status, 0) for status in STATUSES}
