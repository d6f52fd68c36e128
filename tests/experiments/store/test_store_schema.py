"""A store is checked at opening: its tables, columns, value types and schema version."""

import json
import re
import sqlite3
from pathlib import Path

import pytest

from perlin_rl.cli import main
from perlin_rl.experiments.config.parsing import validate
from perlin_rl.experiments.config.sweep_config import SweepConfig
from perlin_rl.experiments.store.results_store import EvalRecord, ResultsStore
from perlin_rl.experiments.store.schema import SCHEMA_VERSION, DamagedStoreError, NewerStoreError
from perlin_rl.experiments.sweep.planning import plan

MC = "MountainCarContinuous-v0"
CONFIG = {"envs": [MC], "noises": ["white"], "seeds": 1}


def _complete_store(path: Path) -> None:
    with ResultsStore(path) as store:
        plan(store, validate(SweepConfig, CONFIG))
        (run,) = store.runs()
        store.start(run["run_id"])
        store.complete(run["run_id"], [EvalRecord(0, "eval", 1.0, 0.0, 1.0, None, 0.1, 1)], 1.0)


def _foreign_runs(db: sqlite3.Connection) -> None:
    db.executescript(
        "DROP TABLE evaluations; DROP TABLE runs; CREATE TABLE runs (run_id TEXT, env TEXT);"
        "CREATE TABLE evaluations (run_id TEXT, timestep INTEGER);"
    )


SPOILS = {
    "wrong columns": (_foreign_runs, "table runs has no column suite: not a results store"),
    "untyped column": (
        lambda db: db.executescript(
            "ALTER TABLE runs RENAME TO old; CREATE TABLE runs (run_id TEXT PRIMARY KEY, env TEXT,"
            " suite TEXT, noise TEXT, seed, config_json TEXT, config_hash TEXT, status TEXT,"
            " started TEXT, finished TEXT, wall_time REAL, error TEXT);"
            "INSERT INTO runs SELECT * FROM old; DROP TABLE old;"
        ),
        "column runs.seed is declared untyped, not INTEGER",
    ),
    "text return": (
        lambda db: db.execute("UPDATE evaluations SET return_mean = 'high'"),
        "column evaluations.return_mean holds a text value where real or integer or null is",
    ),
    "corrupt sweep_json": (
        lambda db: db.execute("UPDATE meta SET value = '{oops' WHERE key = 'sweep_json'"),
        "meta sweep_json is not JSON",
    ),
    "corrupt config_json": (
        lambda db: db.execute("UPDATE runs SET config_json = '{oops'"),
        f"run '{MC}:white:0' has a config_json that is not JSON",
    ),
}


def _spoiled(tmp_path: Path, spoil: str) -> Path:
    path = tmp_path / "results.sqlite"
    _complete_store(path)
    db = sqlite3.connect(path, isolation_level=None)
    db.execute("PRAGMA foreign_keys=OFF")
    SPOILS[spoil][0](db)
    db.close()
    return path


@pytest.mark.parametrize("readonly", [True, False])
@pytest.mark.parametrize("spoil", list(SPOILS))
def test_a_store_of_another_layout_is_refused_at_opening(tmp_path, spoil, readonly):
    path = _spoiled(tmp_path, spoil)
    with pytest.raises(DamagedStoreError, match=re.escape(SPOILS[spoil][1])) as caught:
        ResultsStore(path, readonly=readonly)
    assert str(path) in str(caught.value) and "\n" not in str(caught.value)


@pytest.mark.parametrize("command", ["report", "sweep"])
@pytest.mark.parametrize("spoil", list(SPOILS))
def test_the_cli_names_the_file_and_the_fault_on_one_line(tmp_path, capsys, spoil, command):
    path = _spoiled(tmp_path, spoil)
    before = path.read_bytes()
    argv = (
        ["report", str(tmp_path)]
        if command == "report"
        else ["sweep", "--env", MC, "--noises", "white", "--seeds", "1", "--out", str(tmp_path)]
    )
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"the results store {str(path)!r} is damaged: {SPOILS[spoil][1]}" in err
    assert "rerun to resume" not in err
    assert path.read_bytes() == before


def test_a_new_store_has_the_schema_version(tmp_path):
    with ResultsStore(tmp_path / "results.sqlite") as store:
        assert store.get_meta("schema") == str(SCHEMA_VERSION) == "1"


def test_a_store_without_a_schema_key_is_read_and_gets_it_when_planned(tmp_path):
    path = tmp_path / "results.sqlite"
    _complete_store(path)
    with sqlite3.connect(path) as db:
        db.execute("DELETE FROM meta WHERE key = 'schema'")
    db.close()
    with ResultsStore(path, readonly=True) as store:
        assert store.get_meta("schema") is None and store.counts()["complete"] == 1
    with ResultsStore(path) as store:
        plan(store, validate(SweepConfig, CONFIG))
        assert store.get_meta("schema") == str(SCHEMA_VERSION)


@pytest.mark.parametrize("schema", ["99", "2", "x"])
@pytest.mark.parametrize("readonly", [True, False])
def test_a_newer_schema_is_refused_and_not_rewritten(tmp_path, schema, readonly):
    path = tmp_path / "results.sqlite"
    _complete_store(path)
    with ResultsStore(path) as store:
        store.set_meta({"schema": schema, "versions": json.dumps({"perlin-rl": "9.9.9"})})
    before = path.read_bytes()
    with pytest.raises(NewerStoreError, match=f"has store schema '{schema}', newer than"):
        ResultsStore(path, readonly=readonly)
    assert path.read_bytes() == before
