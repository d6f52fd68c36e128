"""The one door to the backends of a sweep: which exist, the options each takes, and building one.

`local` runs each run in a spawned process, `ray` as a Ray task (`ray_backend`), `jax` every
run of an env in one vmapped program (`jax_backend`); `perlin-rl train` runs its one in-process.
"""

from __future__ import annotations

import multiprocessing
import os
import pickle
from multiprocessing.connection import Connection, wait
from pathlib import Path
from typing import Any

from perlin_rl.experiments.config.run_config import RunConfig
from perlin_rl.experiments.config.sweep_config import SweepConfig
from perlin_rl.experiments.engines.jax_engine import check_jax_sweep
from perlin_rl.experiments.sweep.execution import Backend, Outcome, RunFn, become_worker, execute
from perlin_rl.experiments.sweep.jax_backend import JaxBackend
from perlin_rl.experiments.sweep.ray_backend import RayBackend, check_ray_address

OPTIONS: dict[str, tuple[str, ...]] = {
    "local": ("workers", "retry_failed"),
    "ray": ("workers", "ray_address", "retry_failed"),
    # XLA's devices, not a number of workers, set how many lanes run at once; on a Ray
    # cluster each call of lanes is a task on one whole node.
    "jax": ("ray_address", "retry_failed"),
}
"""The options of `run_sweep` that each backend honours; it refuses the others."""
BACKENDS: tuple[str, ...] = tuple(OPTIONS)


class InlineBackend:
    """Runs one config at a time in this process (what `perlin-rl train` uses).

    :param run_fn: the training function
    :param out: the output dir passed to it
    """

    capacity = 1
    # Ctrl-C raises KeyboardInterrupt inside the run itself.
    interruptible = False

    def __init__(self, run_fn: RunFn, out: Path | None) -> None:
        self._run_fn, self._out = run_fn, out
        self._queued: list[RunConfig] = []

    def submit(self, config: RunConfig) -> None:
        """Queue a run; it executes in the next `wait`."""
        self._queued.append(config)

    def active(self) -> list[str]:
        """Return the queued run ids."""
        return [config.run_id for config in self._queued]

    def wait(self, timeout: float) -> list[Outcome]:
        """Execute the queued runs and return their outcomes."""
        outcomes = [execute(self._run_fn, config, self._out) for config in self._queued]
        self._queued.clear()
        return outcomes

    def cancel(self) -> list[str]:
        """Drop the queued runs."""
        ids = self.active()
        self._queued.clear()
        return ids

    def close(self) -> None:
        """Nothing to release."""


def _child(conn: Connection, payload: bytes, out: Path | None) -> None:
    become_worker()
    # The run function and config arrive pickled so that the imports they need happen here
    # (quietly: perlin_rl.silencers drops the notices of gym and gymnasium-robotics). The
    # payload is ours: LocalBackend.submit pickled it in the parent that spawned this process,
    # and it never passes through a file or a socket, so unpickling it trusts only ourselves.
    run_fn, config = pickle.loads(payload)
    outcome = execute(run_fn, config, out)
    try:
        conn.send(outcome)
    finally:
        conn.close()


class LocalBackend:
    """Runs each config in its own spawned process, at most `workers` at a time.

    A fresh process per run isolates runs from each other (global RNGs, registries, leaks)
    and makes a dying worker (OOM, kill -9) the failure of exactly its run.

    :param workers: processes at once
    :param run_fn: the training function (picklable: a module-level function)
    :param out: the output dir passed to it
    """

    interruptible = True

    def __init__(self, workers: int, run_fn: RunFn, out: Path | None) -> None:
        self.capacity = workers
        self._run_fn, self._out = run_fn, out
        self._context = multiprocessing.get_context("spawn")
        self._procs: dict[str, tuple[Any, Connection]] = {}

    def submit(self, config: RunConfig) -> None:
        """Start a process for the run."""
        receiver, sender = self._context.Pipe(duplex=False)
        payload = pickle.dumps((self._run_fn, config))
        process = self._context.Process(
            target=_child, args=(sender, payload, self._out), name=config.run_id
        )
        process.start()
        sender.close()
        self._procs[config.run_id] = (process, receiver)

    def active(self) -> list[str]:
        """Return the runs whose process has not been collected."""
        return list(self._procs)

    def wait(self, timeout: float) -> list[Outcome]:
        """Collect the runs that sent their outcome or whose process died."""
        handles = [h for proc, conn in self._procs.values() for h in (conn, proc.sentinel)]
        if not handles:
            return []
        ready = set(wait(handles, timeout))
        outcomes = []
        for run_id, (process, conn) in list(self._procs.items()):
            if conn not in ready and process.sentinel not in ready:
                continue
            outcome = None
            try:
                if conn.poll():
                    outcome = conn.recv()
            except (EOFError, OSError):
                pass
            if outcome is None:
                process.join(timeout=1.0)
                if process.is_alive():
                    continue
                reason = f"worker process died with exit code {process.exitcode}"
                outcome = Outcome(run_id, None, reason, None)
            process.join()
            conn.close()
            del self._procs[run_id]
            outcomes.append(outcome)
        return outcomes

    def cancel(self) -> list[str]:
        """Kill every running process (workers ignore SIGTERM: the driver alone stops them)."""
        ids = list(self._procs)
        for process, _ in self._procs.values():
            process.kill()
        for process, conn in self._procs.values():
            process.join()
            conn.close()
        self._procs.clear()
        return ids

    def close(self) -> None:
        """Kill what still runs."""
        self.cancel()


def check_backend(
    name: str,
    config: SweepConfig,
    workers: int | None = None,
    ray_address: str | None = None,
    retry_failed: bool = False,
) -> None:
    """Check a backend, the options given to it and what it can run, before a store is touched.

    :param name: one of BACKENDS
    :param config: the sweep it is to run
    :param workers: runs at once, None = not given
    :param ray_address: a Ray cluster address, None = not given
    :param retry_failed: whether failed runs are to rerun (False = not given)
    :raises ValueError: naming the bad backend, the option it does not take, or a bad value
    """
    if name not in BACKENDS:
        raise ValueError(f"unknown backend {name!r}; choose one of: {', '.join(BACKENDS)}")
    given = {"workers": workers is not None, "ray_address": ray_address is not None}
    given["retry_failed"] = retry_failed
    for option in (option for option, on in given.items() if on and option not in OPTIONS[name]):
        takers = [backend for backend, options in OPTIONS.items() if option in options]
        raise ValueError(
            f"the {name} backend does not take --{option.replace('_', '-')}; choose a backend "
            f"that does: {', '.join(takers)}"
        )
    if workers is not None and workers <= 0:
        raise ValueError(f"workers must be > 0, got {workers}")
    if ray_address is not None:
        check_ray_address(ray_address)
    if name == "jax":
        check_jax_sweep(config)


def make_backend(
    name: str,
    config: SweepConfig,
    workers: int | None,
    run_fn: RunFn,
    out: Path | None,
    ray_address: str | None,
) -> Backend:
    """Build a sweep backend by name (its options checked by `check_backend`).

    :param name: one of BACKENDS
    :param config: the sweep (the jax backend groups its runs into programs by it)
    :param workers: runs at once (> 0); None = the CPU count (local) or the cluster's CPUs (ray)
    :param run_fn: the function that trains one run (local and ray; jax trains its programs)
    :param out: the output dir
    :param ray_address: the Ray cluster (ray; jax: its calls as Ray tasks there)
    :return: the backend
    """
    if name == "local":
        return LocalBackend(workers or os.cpu_count() or 1, run_fn, out)
    if name == "ray":
        return RayBackend(workers, run_fn, out, ray_address)
    if ray_address is not None:
        from perlin_rl.experiments.sweep.jax_ray_backend import JaxRayBackend
        from perlin_rl.jax.ppo.trainer import MAX_LANES

        return JaxRayBackend(config, ray_address, MAX_LANES)
    return JaxBackend(config)
