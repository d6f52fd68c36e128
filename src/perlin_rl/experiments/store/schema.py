"""The layout of a results store and its check at opening: tables, columns, value types.

A foreign, hand-edited or newer store is refused with one line naming the file and the fault.
"""

from __future__ import annotations

import sqlite3
from pathlib import Path

STATUSES = ("pending", "running", "complete", "failed")

# The layout of the tables below. Stores made before the key was written have this layout and
# get the key on their next sweep; a store of a newer schema is refused, never rewritten.
SCHEMA_VERSION = 1
SCHEMA_KEY = "schema"
# Every column the code reads, its declared type, and the SQLite types its values may have.
_TEXT, _INT, _NUMBER = ("text",), ("integer",), ("real", "integer", "null")
_COLUMNS: dict[str, dict[str, tuple[str, tuple[str, ...]]]] = {
    "meta": {"key": ("TEXT", _TEXT), "value": ("TEXT", _TEXT)},
    "runs": {
        "run_id": ("TEXT", _TEXT),
        "env": ("TEXT", _TEXT),
        "suite": ("TEXT", _TEXT),
        "noise": ("TEXT", _TEXT),
        "seed": ("INTEGER", _INT),
        "config_json": ("TEXT", _TEXT),
        "config_hash": ("TEXT", _TEXT),
        "status": ("TEXT", _TEXT),
        "started": ("TEXT", ("text", "null")),
        "finished": ("TEXT", ("text", "null")),
        "wall_time": ("REAL", _NUMBER),
        "error": ("TEXT", ("text", "null")),
    },
    "evaluations": {
        "run_id": ("TEXT", _TEXT),
        "timestep": ("INTEGER", _INT),
        "kind": ("TEXT", _TEXT),
        "return_mean": ("REAL", _NUMBER),
        "return_std": ("REAL", _NUMBER),
        "stochastic_return_mean": ("REAL", _NUMBER),
        "success_rate": ("REAL", _NUMBER),
        "msj": ("REAL", _NUMBER),
        "episodes": ("INTEGER", _INT),
    },
}
# Meta values that are JSON documents, read by the driver and the report.
_JSON_META = ("sweep_json", "versions")


class DamagedStoreError(ValueError):
    """A results store that SQLite cannot read, or that lacks the store's tables.

    :param path: the database file
    :param problem: what is wrong with it
    :param salvageable: whether it is an SQLite database with damaged pages, from which
        `sqlite3 PATH .recover` can read what is left (not an empty or a foreign file)
    """

    def __init__(self, path: Path, problem: str, salvageable: bool = False) -> None:
        super().__init__(f"the results store {str(path)!r} is damaged: {problem}")
        self.path, self.problem, self.salvageable = path, problem, salvageable


class NewerStoreError(ValueError):
    """A results store of a schema newer than this perlin-rl reads: refused, never rewritten.

    :param path: the database file
    :param schema: the schema version in its meta table
    """

    def __init__(self, path: Path, schema: str) -> None:
        super().__init__(
            f"the results store {str(path)!r} has store schema {schema!r}, newer than the "
            f"schema {SCHEMA_VERSION} this perlin-rl {_version()} reads; upgrade perlin-rl to "
            "report or resume it, or choose another --out"
        )
        self.path, self.schema = path, schema


def _version() -> str:
    from perlin_rl import __version__

    return __version__


def check_schema(db: sqlite3.Connection, path: Path) -> None:
    """Check that an opened store has the tables, columns and value types the code reads.

    :param db: the connection (rows as sqlite3.Row)
    :param path: the database file, named in the errors
    :raises DamagedStoreError: naming what is wrong
    :raises NewerStoreError: if its schema version is newer than SCHEMA_VERSION
    """
    # At opening, so that a foreign or hand-edited store is one line naming what is wrong
    # rather than a query's or pandas' traceback later.
    for table, columns in _COLUMNS.items():
        declared = {
            row["name"]: row["type"].upper() for row in db.execute(f"PRAGMA table_info({table})")
        }
        for column, (kind, _) in columns.items():
            if column not in declared:
                raise DamagedStoreError(
                    path, f"table {table} has no column {column}: not a results store"
                )
            if declared[column] != kind:
                raise DamagedStoreError(
                    path,
                    f"column {table}.{column} is declared {declared[column] or 'untyped'}, "
                    f"not {kind}: not a results store",
                )
        for column, (_, allowed) in columns.items():
            marks = ", ".join("?" for _ in allowed)
            sql = f"SELECT typeof({column}) AS t FROM {table} WHERE typeof({column}) NOT IN"
            row = db.execute(f"{sql} ({marks}) LIMIT 1", allowed).fetchone()
            if row is not None:
                raise DamagedStoreError(
                    path,
                    f"column {table}.{column} holds a {row['t']} value where "
                    f"{' or '.join(allowed)} is expected",
                )
    _check_values(db, path)


def _check_values(db: sqlite3.Connection, path: Path) -> None:
    statuses = ", ".join(f"'{status}'" for status in STATUSES)
    bad = db.execute(f"SELECT status FROM runs WHERE status NOT IN ({statuses}) LIMIT 1").fetchone()
    if bad is not None:
        raise DamagedStoreError(
            path, f"a run has status {bad[0]!r}; choose one of: {', '.join(STATUSES)}"
        )
    row = db.execute("SELECT run_id FROM runs WHERE NOT json_valid(config_json) LIMIT 1").fetchone()
    if row is not None:
        raise DamagedStoreError(path, f"run {row[0]!r} has a config_json that is not JSON")
    for key in _JSON_META:
        value = _meta(db, key)
        if value is not None and not db.execute("SELECT json_valid(?)", (value,)).fetchone()[0]:
            raise DamagedStoreError(path, f"meta {key} is not JSON")
    schema = _meta(db, SCHEMA_KEY)
    if schema is not None and (not schema.isdigit() or int(schema) > SCHEMA_VERSION):
        raise NewerStoreError(path, schema)


def _meta(db: sqlite3.Connection, key: str) -> str | None:
    row = db.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
    return None if row is None else row[0]
