import sqlite3

import pytest

from perlin_rl.experiments.store import EvalRecord, ResultsStore


def run_row(run_id: str, seed: int = 0) -> dict:
    return {
        "run_id": run_id,
        "env": "E-v0",
        "suite": "base",
        "noise": run_id,
        "seed": seed,
        "config_json": "{}",
        "config_hash": "h",
    }


RECORDS = [EvalRecord(t, "eval", 1.0 * t, 0.0, 0.5, None, 0.1, 2) for t in (0, 10, 20)]


def test_planning_twice_keeps_one_row_per_run_and_its_status(tmp_path):
    with ResultsStore.in_dir(tmp_path) as store:
        store.add_runs([run_row("a"), run_row("b")])
        store.start("a")
        store.complete("a", RECORDS, 3.0)
        store.add_runs([run_row("a"), run_row("b")])
        assert [(r["run_id"], r["status"]) for r in store.runs()] == [
            ("a", "complete"),
            ("b", "pending"),
        ]
        assert store.counts() == {"pending": 1, "running": 0, "complete": 1, "failed": 0}
        assert [r["timestep"] for r in store.records("a")] == [0, 10, 20]


def test_duplicate_records_are_rejected_and_leave_nothing_behind(tmp_path):
    with ResultsStore.in_dir(tmp_path) as store:
        store.add_runs([run_row("a")])
        store.start("a")
        with pytest.raises(sqlite3.IntegrityError):
            store.complete("a", [RECORDS[0], RECORDS[0]], 1.0)
        assert store.records() == []
        assert store.runs()[0]["status"] == "running"


def test_a_full_disk_leaves_the_run_unwritten_and_the_store_readable(tmp_path):
    many = [EvalRecord(t, "eval", 1.0, 0.0, 0.5, None, 0.1, 2) for t in range(5000)]
    with ResultsStore.in_dir(tmp_path) as store:
        store.add_runs([run_row("a"), run_row("b")])
        store.start("a")
        store.complete("a", RECORDS, 1.0)
        pages = store._db.execute("PRAGMA page_count").fetchone()[0]
        # SQLite's own size cap makes every write past it fail as a full disk would.
        store._db.execute(f"PRAGMA max_page_count = {pages + 2}")
        store.start("b")
        with pytest.raises(sqlite3.OperationalError, match="full"):
            store.complete("b", many, 1.0)
        assert store.records("b") == []
        assert len(store.records("a")) == 3
        assert store.runs()[1]["status"] == "running"


def test_fail_and_reset(tmp_path):
    with ResultsStore.in_dir(tmp_path) as store:
        store.add_runs([run_row("a"), run_row("b")])
        store.start("a")
        store.fail("a", "Traceback\nValueError: x", 0.5)
        store.start("b")
        store.reset(["a", "b"])
        statuses = {r["run_id"]: (r["status"], r["error"]) for r in store.runs()}
        assert statuses == {"a": ("failed", "Traceback\nValueError: x"), "b": ("pending", None)}


def test_a_readonly_store_must_exist(tmp_path):
    with pytest.raises(ValueError, match="no results store"):
        ResultsStore.in_dir(tmp_path, readonly=True)
