import sqlite3

import numpy as np
import pytest

from perlin_rl.experiments.store.results_store import EvalRecord, ResultsStore
from perlin_rl.experiments.store.schema import DamagedStoreError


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


def filled_store(directory) -> ResultsStore:
    """A closed store of 40 complete runs, about 100 KiB: larger than the damage below."""
    records = [EvalRecord(t, "eval", 1.0, 0.0, 0.5, None, 0.1, 2) for t in range(0, 1000, 50)]
    with ResultsStore.in_dir(directory) as store:
        store.add_runs([run_row(f"run{i}", seed=i) for i in range(40)])
        for i in range(40):
            store.complete(f"run{i}", records, 1.0)
    return store


def truncate(path):
    data = path.read_bytes()
    assert len(data) > 32 * 1024
    path.write_bytes(data[: 16 * 1024])


def overwrite_a_page(path):
    data = bytearray(path.read_bytes())
    data[5 * 4096 + 64 : 5 * 4096 + 3000] = b"\xff" * (3000 - 64)
    path.write_bytes(bytes(data))


DAMAGES = {
    "truncated": (truncate, "database disk image is malformed", True),
    "random bytes": (
        lambda p: p.write_bytes(np.random.default_rng(0).bytes(50_000)),
        "file is not a database",
        False,
    ),
    "overwritten page": (overwrite_a_page, "page 6", True),
}


@pytest.mark.parametrize("readonly", [True, False], ids=["read", "write"])
@pytest.mark.parametrize("damage", list(DAMAGES))
def test_a_damaged_store_is_refused_when_opened(tmp_path, damage, readonly):
    path = filled_store(tmp_path).path
    spoil, problem, salvageable = DAMAGES[damage]
    spoil(path)
    with pytest.raises(DamagedStoreError) as caught:
        ResultsStore(path, readonly=readonly)
    message = str(caught.value)
    assert message.startswith(f"the results store {str(path)!r} is damaged: ")
    assert problem in message and "\n" not in message
    assert caught.value.salvageable is salvageable


def test_an_empty_file_is_no_store_to_read_but_a_new_one_to_write(tmp_path):
    path = tmp_path / "results.sqlite"
    path.write_bytes(b"")
    with pytest.raises(DamagedStoreError, match=r"the file is empty \(0 bytes\)"):
        ResultsStore(path, readonly=True)
    with ResultsStore(path) as store:
        assert store.counts()["pending"] == 0


def test_an_sqlite_file_of_other_tables_is_not_a_store(tmp_path):
    path = tmp_path / "results.sqlite"
    with sqlite3.connect(path) as db:
        db.execute("CREATE TABLE other (x)")
    for readonly in (True, False):
        with pytest.raises(DamagedStoreError, match="no table meta, runs, evaluations"):
            ResultsStore(path, readonly=readonly)


def test_reading_a_store_leaves_no_wal_files_and_writes_nothing(tmp_path):
    path = filled_store(tmp_path).path
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.sqlite"]
    with ResultsStore(path, readonly=True) as store:
        assert len(store.runs("complete")) == 40
        with pytest.raises(sqlite3.OperationalError, match="readonly"):
            store.add_runs([run_row("new", seed=99)])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.sqlite"]


def test_reading_beside_a_writer_keeps_its_wal_files(tmp_path):
    with ResultsStore.in_dir(tmp_path) as writer:
        writer.add_runs([run_row("a")])
        with ResultsStore.in_dir(tmp_path, readonly=True) as reader:
            assert [r["run_id"] for r in reader.runs()] == ["a"]
        assert (tmp_path / "results.sqlite-wal").exists()
        writer.add_runs([run_row("b", seed=1)])
    with ResultsStore.in_dir(tmp_path, readonly=True) as reader:
        assert [r["run_id"] for r in reader.runs()] == ["a", "b"]
