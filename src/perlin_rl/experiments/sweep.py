"""A sweep: plan a grid of runs into the store, resume it, run it on a backend (`run_sweep`).

`run_sweep` is the one door to the backends; `driver` runs the planned runs on one of them.
"""

from __future__ import annotations

import fcntl
import json
import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from functools import partial
from importlib import metadata
from pathlib import Path
from types import FrameType
from typing import Any

from perlin_rl.experiments.backends import InlineBackend, check_backend, make_backend
from perlin_rl.experiments.config import RunConfig, RunSettings, SweepConfig, config_hash
from perlin_rl.experiments.driver import SweepSummary, drive, summarize
from perlin_rl.experiments.execution import RunFn
from perlin_rl.experiments.jax_engine import ENGINE as JAX_ENGINE
from perlin_rl.experiments.jax_engine import store_meta as jax_store_meta
from perlin_rl.experiments.output_dir import left_as_found, output_dir
from perlin_rl.experiments.run import run_training
from perlin_rl.experiments.store import SCHEMA_KEY, SCHEMA_VERSION, ResultsStore, utc_now

# Distributions whose versions a report names (what produced the numbers).
VERSIONED = (
    "perlin-rl",
    "numpy",
    "torch",
    "stable-baselines3",
    "sb3-contrib",
    "gymnasium",
    "gymnasium-robotics",
    "mujoco",
    "dm-control",
    "metaworld",
    "pybullet",
    "colorednoise",
    "rliable",
    "ray",
)
_TRAIN_WITH_BAR = partial(run_training, progress_bar=True)


def package_versions() -> dict[str, str]:
    """Return the installed versions of the packages that shape the results.

    :return: distribution name -> version (or "not installed"), and "python"
    """
    versions = {"python": sys.version.split()[0]}
    for name in VERSIONED:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


@contextmanager
def _exclusive(out: Path) -> Iterator[None]:
    # Two drivers writing one store would race on its statuses; the lock dies with the process.
    with open(out / ".lock", "w") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ValueError(f"another sweep is writing to {str(out)!r}") from None
        yield


def planned_rows(config: SweepConfig) -> list[dict[str, Any]]:
    """Resolve every run of a sweep into its row of the store, without touching any store.

    Resolving applies the suite presets, which refuse settings a preset cannot take (an
    n_envs that does not divide its samples), so a sweep calls it before creating its store.

    :param config: the sweep
    :return: one mapping per run, in sweep order, as `ResultsStore.add_runs` takes them
    :raises ValueError: naming a setting the presets refuse
    """
    rows = []
    for run in config.runs():
        resolved = run.resolved()
        rows.append(
            {
                "run_id": run.run_id,
                "env": run.env,
                "suite": run.suite,
                "noise": run.noise.name,
                "seed": run.seed,
                "config_json": json.dumps(resolved, sort_keys=True),
                "config_hash": config_hash(resolved),
            }
        )
    return rows


def plan(
    store: ResultsStore,
    config: SweepConfig,
    retry_failed: bool = False,
    rows: list[dict[str, Any]] | None = None,
) -> list[RunConfig]:
    """Put the sweep's runs in the store and return those still to do.

    A store holds one sweep config: another config is refused, before anything is written.
    Complete runs are skipped, pending and running (interrupted) ones are returned, failed
    ones only with retry_failed.

    :param store: the store of the output dir
    :param config: the sweep
    :param retry_failed: also return the failed runs
    :param rows: `planned_rows(config)` if already computed
    :return: the runs to execute, in sweep order
    :raises ValueError: if the store was made by another sweep config
    """
    document = config.model_dump(mode="json")
    digest = config_hash(document)
    stored = store.get_meta("sweep_hash")
    if stored is not None and stored != digest:
        differs = _differences(json.loads(store.get_meta("sweep_json") or "{}"), document)
        raise ValueError(
            f"{str(store.path)!r} holds results of another config ({differs}); use another "
            "--out, or the config that made it"
        )
    rows = planned_rows(config) if rows is None else rows
    stored_runs = {row["run_id"]: row for row in store.runs()}
    for row in rows:
        there = stored_runs.get(row["run_id"])
        if there is not None and there["config_hash"] != row["config_hash"]:
            raise ValueError(
                f"run {row['run_id']!r} in {str(store.path)!r} was made with another resolved "
                "config (a preset or default changed); use another --out"
            )
    meta = {"sweep_hash": digest, "sweep_json": json.dumps(document, sort_keys=True)}
    if stored is None:
        meta["created"] = utc_now()
    meta["versions"] = json.dumps(package_versions())
    meta[SCHEMA_KEY] = str(SCHEMA_VERSION)
    store.set_meta(meta)
    store.add_runs(rows)
    stored_runs = {row["run_id"]: row for row in store.runs()}
    runs = config.runs()
    wanted = {"pending", "running"} | ({"failed"} if retry_failed else set())
    return [run for run in runs if stored_runs[run.run_id]["status"] in wanted]


def _differences(stored: dict[str, Any], wanted: dict[str, Any], most: int = 3) -> str:
    # Name what the store holds where it differs, so that a user sees which flag to change.
    keys = [k for k in sorted(stored.keys() | wanted.keys()) if stored.get(k) != wanted.get(k)]
    parts = [
        "{} {} there, {} here".format(key, *map(_short, _arms(stored.get(key), wanted.get(key))))
        for key in keys[:most]
    ]
    if len(keys) > most:
        parts.append(f"{len(keys) - most} more keys differ")
    return "; ".join(parts) or "an older sweep hash"


def _arms(there: Any, here: Any) -> tuple[Any, Any]:
    # Noise arms by name when the names differ, else the first arm that differs, in full.
    def names(value: Any) -> list[str] | None:
        named = isinstance(value, list) and all(isinstance(a, dict) and "name" in a for a in value)
        return [arm["name"] for arm in value] if named else None

    if names(there) is None or names(here) is None:
        return there, here
    if names(there) != names(here):
        return names(there), names(here)
    return next((a, b) for a, b in zip(there, here, strict=True) if a != b)


def _short(value: Any, width: int = 90) -> str:
    text = json.dumps(value, sort_keys=True)
    return text if len(text) <= width else text[: width - 3] + "..."


def run_sweep(
    config: SweepConfig,
    out: str | Path,
    backend: str = "local",
    workers: int | None = None,
    ray_address: str | None = None,
    retry_failed: bool = False,
    run_fn: RunFn = run_training,
) -> SweepSummary:
    """Run (or resume) a sweep into an output dir.

    :param config: the sweep
    :param out: the output dir: its store, TensorBoard logs under tb/, models under models/
    :param backend: one of `backends.BACKENDS`: "local" (spawned processes), "ray" (Ray
        tasks) or "jax" (the jax engine: each env's runs vmapped in one program)
    :param workers: runs at once (> 0; local and ray); None = the CPU count, or the Ray
        cluster's CPUs
    :param ray_address: an existing Ray cluster (ray; jax: each call of lanes a task there);
        None = a local Ray (ray), this machine (jax)
    :param retry_failed: rerun the runs that failed before
    :param run_fn: the function that trains one run (a module-level function; local and ray)
    :return: what the store holds afterwards
    :raises ValueError: on bad arguments (an option the backend does not take), a sweep the
        backend cannot run, or a store made by another sweep config or engine
    """
    # Every check that needs no store runs before the output dir is created.
    check_backend(backend, config, workers, ray_address, retry_failed)
    rows = planned_rows(config)
    with left_as_found(out) as found:
        out = output_dir(out)
        with _exclusive(out), ResultsStore.in_dir(out) as store:
            _check_engine(store, out, backend)
            todo = plan(store, config, retry_failed, rows)
            if backend == JAX_ENGINE:
                store.set_meta(jax_store_meta(ray_address))
            total = len(store.runs())
            print(_grid_line(config, store.counts()["complete"], len(todo)), flush=True)
            found.keep()
            if not todo:
                return summarize(store, total, {}, interrupted=False)
            runner = make_backend(backend, config, workers, run_fn, out, ray_address)
            return drive(store, todo, runner, total)


def _check_engine(store: ResultsStore, out: Path, backend: str) -> None:
    # One store, one engine: the jax engine's numbers differ from SB3's (float32, its own RNG).
    engine = store.get_meta("engine")
    if backend == JAX_ENGINE:
        if engine not in (None, JAX_ENGINE) or (engine is None and store.counts()["complete"]):
            raise ValueError(f"{str(out)!r} holds runs of another engine; use another --out")
    elif engine is not None:
        raise ValueError(
            f"{str(out)!r} holds runs of the {engine} engine; resume it with --backend "
            f"{engine}, or choose another --out"
        )


def train(
    config: RunConfig,
    out: str | Path,
    run_fn: RunFn = _TRAIN_WITH_BAR,
) -> SweepSummary:
    """Train one run in this process, with SB3's progress bar, into an output dir's store.

    The run is a sweep of one: rerunning the same command skips it once complete, and
    retries it if it failed. Ctrl-C or SIGTERM raises KeyboardInterrupt with the run put back
    to pending.

    :param config: the run
    :param out: the output dir
    :param run_fn: the function that trains it
    :return: what the store holds afterwards
    """
    settings = {name: getattr(config, name) for name in RunSettings.model_fields}
    sweep = SweepConfig(envs=[config.env], noises=[config.noise], seeds=[config.seed], **settings)
    rows = planned_rows(sweep)
    with left_as_found(out) as found:
        out = output_dir(out)
        with _exclusive(out), ResultsStore.in_dir(out) as store, _interrupt_on_sigterm():
            todo = plan(store, sweep, retry_failed=True, rows=rows)
            found.keep()
            return drive(store, todo, InlineBackend(run_fn, out), len(store.runs()))


@contextmanager
def _interrupt_on_sigterm() -> Iterator[None]:
    # A run in this process stops on SIGTERM as on Ctrl-C: KeyboardInterrupt, the run back to
    # pending, instead of dying with it marked running.
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum: int, frame: FrameType | None) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _grid_line(config: SweepConfig, complete: int, todo: int) -> str:
    # Said before the work starts: a suite times noises times seeds grows fast.
    envs, noises, seeds = len(config.all_envs()), len(config.noises), len(config.seeds)
    total = envs * noises * seeds
    return (
        f"sweep: {total} runs ({envs} envs x {noises} noises x {seeds} seeds) of "
        f"{config.timesteps:,} steps, {total * config.timesteps:,} steps in all; "
        f"{complete} complete, {todo} to run"
    )
