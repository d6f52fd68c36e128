"""A sweep: plan a grid of runs into the store, resume it, run it on a backend (`run_sweep`).

`run_sweep` is the one door to the backends; `planning` puts the runs in the store, `driver`
runs them on a backend.
"""

from __future__ import annotations

import fcntl
import signal
import threading
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from functools import partial
from pathlib import Path
from types import FrameType

from perlin_rl.experiments.config.run_config import RunConfig
from perlin_rl.experiments.config.settings import RunSettings
from perlin_rl.experiments.config.sweep_config import SweepConfig
from perlin_rl.experiments.engines.jax_engine import ENGINE as JAX_ENGINE
from perlin_rl.experiments.engines.jax_engine import store_meta as jax_store_meta
from perlin_rl.experiments.engines.sb3_engine import run_training
from perlin_rl.experiments.store.results_store import ResultsStore
from perlin_rl.experiments.sweep.backends import InlineBackend, check_backend, make_backend
from perlin_rl.experiments.sweep.driver import SweepSummary, drive, summarize
from perlin_rl.experiments.sweep.execution import RunFn
from perlin_rl.experiments.sweep.output_dir import left_as_found, output_dir
from perlin_rl.experiments.sweep.planning import plan, planned_rows

_TRAIN_WITH_BAR = partial(run_training, progress_bar=True)


@contextmanager
def _exclusive(out: Path) -> Iterator[None]:
    # Two drivers writing one store would race on its statuses; the lock dies with the process.
    with open(out / ".lock", "w") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ValueError(f"another sweep is writing to {str(out)!r}") from None
        yield


def run_sweep(
    config: SweepConfig,
    out: str | Path,
    backend: str = "local",
    workers: int | None = None,
    ray_address: str | None = None,
    retry_failed: bool = False,
    run_fn: RunFn = run_training,
    only_envs: Sequence[str] | None = None,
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
    :param only_envs: run only these envs' runs of the sweep; the store still plans the whole
        grid, so a later command without them runs the rest (None = every env)
    :return: what the store holds afterwards
    :raises ValueError: on bad arguments (an option the backend does not take, an env of
        only_envs that is not the sweep's), a sweep the backend cannot run, or a store made by
        another sweep config or engine
    """
    # Every check that needs no store runs before the output dir is created.
    check_backend(backend, config, workers, ray_address, retry_failed)
    _check_only_envs(config, only_envs)
    rows = planned_rows(config)
    with left_as_found(out) as found:
        out = output_dir(out)
        with _exclusive(out), ResultsStore.in_dir(out) as store:
            _check_engine(store, out, backend)
            todo = plan(store, config, retry_failed, rows)
            if backend == JAX_ENGINE:
                store.set_meta(jax_store_meta(config, ray_address))
            total = len(store.runs())
            line = _grid_line(config, store.counts()["complete"], len(todo))
            if only_envs is not None:
                wanted = set(only_envs)
                left = len(todo)
                todo = [run for run in todo if run.env in wanted]
                line += f", of which {len(todo)} here (--only-env), {left - len(todo)} left"
            print(line, flush=True)
            found.keep()
            if not todo:
                return summarize(store, total, {}, interrupted=False)
            runner = make_backend(backend, config, workers, run_fn, out, ray_address)
            return drive(store, todo, runner, total)


def _check_only_envs(config: SweepConfig, only_envs: Sequence[str] | None) -> None:
    # A typo would otherwise run nothing and say nothing.
    if only_envs is None:
        return
    envs = config.all_envs()
    strangers = [env for env in only_envs if env not in envs]
    if strangers:
        raise ValueError(
            f"--only-env {strangers[0]!r} is not an env of this sweep; its envs: {', '.join(envs)}"
        )
    if not only_envs:
        raise ValueError(f"--only-env names no env; this sweep's envs: {', '.join(envs)}")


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
