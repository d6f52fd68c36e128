"""Where the runs of a sweep execute: in-process, in local spawned processes, or as Ray tasks.

Every backend runs `execute(run_fn, config, out)` and hands its Outcome back to the driver.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import pickle
import signal
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from pathlib import Path
from typing import Any, Protocol

from perlin_rl.experiments.config import RunConfig
from perlin_rl.experiments.store import EvalRecord

BACKENDS = ("local", "ray")
RunFn = Callable[[RunConfig, Path | None], Sequence[EvalRecord]]
_PR_SET_PDEATHSIG = 1


@dataclass(frozen=True)
class Outcome:
    """What a run gives back to the driver.

    :param run_id: the run
    :param records: its records, None if it failed
    :param error: the traceback or the reason it failed, None on success
    :param wall_time: seconds the run took, None if unknown (its worker died)
    """

    run_id: str
    records: list[EvalRecord] | None
    error: str | None
    wall_time: float | None


def execute(run_fn: RunFn, config: RunConfig, out: Path | None) -> Outcome:
    """Run one config in this process and capture its records or its error.

    :param run_fn: the training function, e.g. `perlin_rl.experiments.run.run_training`
    :param config: the run
    :param out: the sweep's output dir (TensorBoard logs, models), or None
    :return: the outcome
    """
    start = time.perf_counter()
    try:
        records = list(run_fn(config, out))
    except Exception:
        return Outcome(config.run_id, None, traceback.format_exc(), time.perf_counter() - start)
    return Outcome(config.run_id, records, None, time.perf_counter() - start)


class Backend(Protocol):
    """The protocol the sweep driver uses to execute runs."""

    capacity: int
    interruptible: bool

    def submit(self, config: RunConfig) -> None:
        """Start a run."""

    def active(self) -> list[str]:
        """Return the run ids started and not yet returned."""

    def wait(self, timeout: float) -> list[Outcome]:
        """Return the outcomes of runs that ended, waiting at most `timeout` seconds."""

    def cancel(self) -> list[str]:
        """Stop every active run and return their ids."""

    def close(self) -> None:
        """Release the backend's resources."""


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


def _die_with_parent() -> None:
    # A driver killed with SIGKILL cannot stop its workers; on Linux the kernel then sends
    # them SIGTERM, so no orphan keeps training for hours.
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)


def _child(conn: Connection, payload: bytes, out: Path | None) -> None:
    # The driver alone decides when to stop: a terminal's Ctrl-C also reaches this process.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent()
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
        """Terminate every running process."""
        ids = list(self._procs)
        for process, _ in self._procs.values():
            process.terminate()
        for process, conn in self._procs.values():
            process.join(timeout=10.0)
            if process.is_alive():
                process.kill()
                process.join()
            conn.close()
        self._procs.clear()
        return ids

    def close(self) -> None:
        """Terminate what still runs."""
        self.cancel()


def check_backend(name: str, workers: int | None, ray_address: str | None) -> None:
    """Check backend arguments before a sweep touches its store.

    :param name: "local" or "ray"
    :param workers: runs at once, None = default
    :param ray_address: a Ray cluster address, None = local
    :raises ValueError: naming the bad argument
    """
    if name not in BACKENDS:
        raise ValueError(f"unknown backend {name!r}; choose one of: {', '.join(BACKENDS)}")
    if workers is not None and workers <= 0:
        raise ValueError(f"workers must be > 0, got {workers}")
    if ray_address is not None:
        if name != "ray":
            raise ValueError("a Ray address needs the ray backend (--backend ray)")
        from perlin_rl.experiments.ray_backend import check_ray_address

        check_ray_address(ray_address)


def make_backend(
    name: str, workers: int | None, run_fn: RunFn, out: Path | None, ray_address: str | None
) -> Backend:
    """Build a sweep backend by name.

    :param name: "local" or "ray"
    :param workers: runs at once (> 0); None = the CPU count (local) or the cluster's CPUs (ray)
    :param run_fn: the training function
    :param out: the output dir
    :param ray_address: the Ray cluster (ray only)
    :return: the backend
    """
    check_backend(name, workers, ray_address)
    if name == "local":
        return LocalBackend(workers or os.cpu_count() or 1, run_fn, out)
    # Imported here: ray_backend builds on this module's Outcome and execute.
    from perlin_rl.experiments.ray_backend import RayBackend

    return RayBackend(workers, run_fn, out, ray_address)
