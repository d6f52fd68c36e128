import fcntl
import os
import signal
import sqlite3
import subprocess
import sys
import time
from dataclasses import astuple
from pathlib import Path

import pytest
import sweep_fakes
from _sweep_driver import CONFIG as DRIVER_CONFIG

from perlin_rl.experiments.config.parsing import validate
from perlin_rl.experiments.config.sweep_config import SweepConfig
from perlin_rl.experiments.store.results_store import ResultsStore
from perlin_rl.experiments.sweep.planning import plan
from perlin_rl.experiments.sweep.runner import run_sweep

GRID = {"envs": ["MountainCarContinuous-v0"], "noises": ["perlin", "white"], "seeds": 2}
HERE = Path(__file__).parent


def sweep_config(**changes) -> SweepConfig:
    return validate(SweepConfig, {**GRID, **changes})


def stored_records(out: Path) -> dict[str, list[tuple]]:
    with ResultsStore.in_dir(out) as store:
        return sweep_fakes.records_by_run(store)


def expected(config: SweepConfig) -> dict[str, list[tuple]]:
    return {
        run.run_id: sorted(astuple(r) for r in sweep_fakes.expected_records(run))
        for run in config.runs()
    }


def as_sorted(records: dict[str, list[tuple]]) -> dict[str, list[tuple]]:
    return {run_id: sorted(rows) for run_id, rows in records.items()}


def test_local_sweep_completes_and_a_rerun_adds_nothing(tmp_path):
    config = sweep_config()
    summary = run_sweep(config, tmp_path, workers=2, run_fn=sweep_fakes.fake_run)
    assert (summary.total, summary.complete, summary.failed, summary.pending) == (4, 4, 0, 0)
    assert as_sorted(stored_records(tmp_path)) == expected(config)
    again = run_sweep(config, tmp_path, workers=2, run_fn=sweep_fakes.failing_run)
    assert (again.complete, again.failed) == (4, 0)  # nothing reran: failing_run never ran
    assert as_sorted(stored_records(tmp_path)) == expected(config)
    with ResultsStore.in_dir(tmp_path) as store:
        runs = store.runs()
        assert all(r["wall_time"] is not None and r["finished"] for r in runs)
        assert store._db.execute("PRAGMA journal_mode").fetchone()[0] == "wal"


def test_a_sweep_says_its_size_before_it_starts(tmp_path, capsys):
    config = sweep_config(timesteps=5000)
    run_sweep(config, tmp_path, workers=1, run_fn=sweep_fakes.failing_run)
    first = capsys.readouterr().out.splitlines()[0]
    assert first == (
        "sweep: 4 runs (1 envs x 2 noises x 2 seeds) of 5,000 steps, 20,000 steps in all; "
        "0 complete, 4 to run"
    )
    run_sweep(config, tmp_path, workers=1, run_fn=sweep_fakes.fake_run, retry_failed=True)
    assert capsys.readouterr().out.splitlines()[0].endswith("3 complete, 1 to run")


def test_a_failing_run_is_recorded_and_the_others_complete(tmp_path):
    config = sweep_config()
    summary = run_sweep(config, tmp_path, workers=2, run_fn=sweep_fakes.failing_run)
    bad = "MountainCarContinuous-v0:white:1"
    assert (summary.complete, summary.failed) == (3, 1)
    assert summary.failures == {bad: "RuntimeError: diverged on purpose"}
    with ResultsStore.in_dir(tmp_path) as store:
        (failed,) = store.runs("failed")
        assert failed["run_id"] == bad and "diverged on purpose" in failed["error"]
        assert store.records(bad) == []
    kept = run_sweep(config, tmp_path, workers=2, run_fn=sweep_fakes.fake_run)
    assert (kept.complete, kept.failed) == (3, 1)
    retried = run_sweep(config, tmp_path, workers=2, retry_failed=True, run_fn=sweep_fakes.fake_run)
    assert (retried.complete, retried.failed) == (4, 0)
    assert as_sorted(stored_records(tmp_path)) == expected(config)


def test_a_worker_that_dies_fails_only_its_run(tmp_path):
    summary = run_sweep(sweep_config(), tmp_path, workers=2, run_fn=sweep_fakes.dying_run)
    assert (summary.complete, summary.failed) == (3, 1)
    assert summary.failures == {
        "MountainCarContinuous-v0:perlin:0": "worker process died with exit code 9"
    }


def test_a_store_of_another_config_is_refused(tmp_path):
    run_sweep(sweep_config(), tmp_path, workers=1, run_fn=sweep_fakes.fake_run)
    with pytest.raises(
        ValueError, match=r"another config \(seeds \[0, 1\] there, \[0, 1, 2\] here\)"
    ):
        run_sweep(sweep_config(seeds=3), tmp_path, workers=1, run_fn=sweep_fakes.fake_run)
    assert len(stored_records(tmp_path)) == 4


def test_a_second_driver_on_the_same_dir_is_refused(tmp_path):
    with open(tmp_path / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        with pytest.raises(ValueError, match="another sweep is writing"):
            run_sweep(sweep_config(), tmp_path, workers=1, run_fn=sweep_fakes.fake_run)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"workers": 0}, "workers must be > 0"),
        ({"backend": "slurm"}, "unknown backend 'slurm'; choose one of: local, ray, jax"),
        (
            {"ray_address": "127.0.0.1:1"},
            "the local backend does not take --ray-address; choose a backend that does: ray, jax",
        ),
        (
            {"backend": "jax", "workers": 3},
            "the jax backend does not take --workers; choose a backend that does: local, ray",
        ),
        (
            {"backend": "jax", "ray_address": "127.0.0.1:1"},
            "Ray address '127.0.0.1:1' does not answer",
        ),
        # Item 3 of issue 28: the jax engine's own checks run before the store is created.
        ({"backend": "jax", "envs": ["Pendulum-v1"]}, "'Pendulum-v1' has no JAX version"),
    ],
)
def test_bad_backend_arguments_touch_nothing(tmp_path, kwargs, message):
    options = {key: value for key, value in kwargs.items() if key != "envs"}
    config = sweep_config(envs=kwargs.get("envs", GRID["envs"]))
    with pytest.raises(ValueError, match=message):
        run_sweep(config, tmp_path / "out", run_fn=sweep_fakes.fake_run, **options)
    assert not (tmp_path / "out").exists()


def test_only_env_runs_one_env_of_the_grid_and_a_later_sweep_runs_the_rest(tmp_path, capsys):
    config = sweep_config(envs=["MountainCarContinuous-v0", "Pendulum-v1"], seeds=1)
    only = ["Pendulum-v1"]
    first = run_sweep(config, tmp_path, workers=1, run_fn=sweep_fakes.fake_run, only_envs=only)
    assert (first.total, first.complete, first.pending) == (4, 2, 2)
    assert (
        capsys.readouterr()
        .out.splitlines()[0]
        .endswith("0 complete, 4 to run, of which 2 here (--only-env), 2 left")
    )
    with ResultsStore.in_dir(tmp_path) as store:
        done = {row["run_id"] for row in store.runs() if row["status"] == "complete"}
    assert done == {run.run_id for run in config.runs() if run.env == "Pendulum-v1"}
    rest = run_sweep(config, tmp_path, workers=1, run_fn=sweep_fakes.fake_run)
    assert (rest.complete, rest.pending) == (4, 0)
    assert as_sorted(stored_records(tmp_path)) == expected(config)


@pytest.mark.parametrize(
    ("only", "message"),
    [
        (["Pendulum-v1"], "--only-env 'Pendulum-v1' is not an env of this sweep; its envs: Mou"),
        ([], "--only-env names no env; this sweep's envs: MountainCarContinuous-v0"),
    ],
)
def test_only_env_outside_the_sweep_is_refused_before_anything_is_written(tmp_path, only, message):
    with pytest.raises(ValueError, match=message):
        run_sweep(sweep_config(), tmp_path / "out", run_fn=sweep_fakes.fake_run, only_envs=only)
    assert not (tmp_path / "out").exists()


def test_plan_returns_interrupted_runs_and_failed_ones_on_request(tmp_path):
    config = sweep_config()
    with ResultsStore.in_dir(tmp_path) as store:
        first = plan(store, config)
        assert [r.run_id for r in first] == [r.run_id for r in config.runs()]
        a, b, c, _ = (r.run_id for r in first)
        store.start(a)
        store.start(b)
        store.complete(b, sweep_fakes.expected_records(first[1]), 1.0)
        store.start(c)
        store.fail(c, "boom", 1.0)
        assert [r.run_id for r in plan(store, config)] == [a, first[3].run_id]
        assert c in [r.run_id for r in plan(store, config, retry_failed=True)]


def _start_driver(out: Path, seconds: float) -> subprocess.Popen:
    # Keep the caller's PYTHONPATH so the driver imports the same perlin_rl as the tests.
    path = os.pathsep.join(filter(None, [str(HERE), os.environ.get("PYTHONPATH")]))
    env = {**os.environ, "FAKE_RUN_SECONDS": str(seconds), "PYTHONPATH": path}
    return subprocess.Popen(
        [sys.executable, str(HERE / "_sweep_driver.py"), str(out)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )


def _wait_for_complete(out: Path, count: int, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            with ResultsStore.in_dir(out, readonly=True) as store:
                if store.counts()["complete"] >= count:
                    return
        except (ValueError, sqlite3.OperationalError):
            pass  # the driver has not created the store or its tables yet
        time.sleep(0.1)
    raise AssertionError(f"fewer than {count} runs complete after {timeout} s")


@pytest.mark.slow
@pytest.mark.parametrize("kill", [signal.SIGTERM, signal.SIGKILL])
def test_a_killed_sweep_resumes_with_nothing_lost_or_duplicated(tmp_path, kill):
    driver = _start_driver(tmp_path, seconds=1.0)
    try:
        _wait_for_complete(tmp_path, 2)
        driver.send_signal(kill)
        driver.wait(timeout=30)
    finally:
        driver.kill()
    with ResultsStore.in_dir(tmp_path) as store:
        counts = store.counts()
        done = {r["run_id"] for r in store.runs("complete")}
    assert 2 <= counts["complete"] < 8
    if kill == signal.SIGTERM:
        assert counts["running"] == 0  # a clean stop puts interrupted runs back to pending
    # Every complete run has exactly its records; unfinished runs have none.
    assert set(stored_records(tmp_path)) == done
    config = validate(SweepConfig, DRIVER_CONFIG)
    summary = run_sweep(config, tmp_path, workers=2, run_fn=sweep_fakes.fake_run)
    assert (summary.complete, summary.failed, summary.pending) == (8, 0, 0)
    assert as_sorted(stored_records(tmp_path)) == expected(config)


def test_a_store_of_other_noise_parameters_names_the_arm_that_differs(tmp_path):
    slow = {"name": "perlin", "kind": "perlin", "noise_kwargs": {"k_speed": 0.1}}
    run_sweep(sweep_config(noises=[slow]), tmp_path, workers=1, run_fn=sweep_fakes.fake_run)
    with pytest.raises(ValueError) as caught:
        run_sweep(sweep_config(noises=["perlin"]), tmp_path, workers=1, run_fn=sweep_fakes.fake_run)
    message = str(caught.value)
    assert (
        'noises {"kind": "perlin", "name": "perlin", "noise_kwargs": {"k_speed": 0.1}} there'
        in message
    )
    assert '{"kind": "perlin", "name": "perlin", "noise_kwargs": {}} here' in message


def test_a_store_of_the_jax_engine_is_refused_by_the_sb3_backends(tmp_path: Path) -> None:
    with ResultsStore.in_dir(tmp_path) as store:
        store.set_meta({"engine": "jax"})
    config = SweepConfig(envs=["MountainCarContinuous-v0"], noises=["white"], seeds=1)
    with pytest.raises(
        ValueError, match="holds runs of the jax engine; resume it with --backend jax"
    ):
        run_sweep(config, tmp_path, workers=1)
    with ResultsStore.in_dir(tmp_path, readonly=True) as store:
        assert store.runs() == []
