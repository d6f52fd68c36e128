"""What every backend shares: the Outcome of a run, how a run executes, and a backend's protocol.

It imports no backend, so that the backends (and the door that picks one) all build on it.
"""

from __future__ import annotations

import ctypes
import signal
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from perlin_rl.experiments.config.run_config import RunConfig
from perlin_rl.experiments.store.results_store import EvalRecord

RunFn = Callable[[RunConfig, Path | None], Sequence[EvalRecord]]
_PR_SET_PDEATHSIG = 1


@dataclass(frozen=True)
class Outcome:
    """What a run gives back to the driver.

    :param run_id: the run
    :param records: its records, None if it failed or did not run
    :param error: the traceback or the reason it failed; None on success, and with no records
        for a run that did not start (its engine ended first: it stays to do)
    :param wall_time: seconds the run took, None if unknown (its worker died)
    """

    run_id: str
    records: list[EvalRecord] | None
    error: str | None
    wall_time: float | None


def execute(run_fn: RunFn, config: RunConfig, out: Path | None) -> Outcome:
    """Run one config in this process and capture its records or its error.

    :param run_fn: the training function, e.g. the SB3 engine's `run_training`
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


def become_worker() -> None:
    """Make this process a worker of the driver that spawned it: the driver alone stops it.

    Ctrl-C and `timeout`'s SIGTERM reach the whole process group; the worker ignores both,
    and the driver, which records what was interrupted, kills it. A driver killed with SIGKILL
    cannot: on Linux the kernel then kills the worker, so no orphan trains for hours.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
