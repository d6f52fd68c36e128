"""The sweep driver's loop: hand runs to a backend, write their outcomes, stop on a signal.

The driver alone writes the store; Ctrl-C or SIGTERM stops it with every finished run kept.
"""

from __future__ import annotations

import os
import signal
import sqlite3
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from contextlib import nullcontext, suppress
from dataclasses import dataclass, field
from types import FrameType

from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from perlin_rl.experiments.config.run_config import RunConfig
from perlin_rl.experiments.store.results_store import ResultsStore
from perlin_rl.experiments.sweep.execution import Backend

_POLL_SECONDS = 0.5
# timeout(1) sends its signal to the command and then to its process group, so the driver gets
# it twice at once: one request. A second one later aborts.
_ONE_REQUEST_SECONDS = 1.0


@dataclass
class SweepSummary:
    """What a sweep invocation left in the store.

    :param total: runs of the sweep
    :param complete: runs complete (this and earlier invocations)
    :param failed: runs failed
    :param pending: runs still to do (interrupted or never started)
    :param interrupted: whether a signal stopped the sweep
    :param failures: the last line of each failed run's error, by run id
    """

    total: int
    complete: int
    failed: int
    pending: int
    interrupted: bool = False
    failures: dict[str, str] = field(default_factory=dict)


class _StopOnSignal:
    # The first SIGINT/SIGTERM asks the driver to stop; a second one aborts at once.
    def __init__(self) -> None:
        self.requested = False
        self._at = 0.0
        self._previous: dict[int, object] = {}

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        now = time.monotonic()
        if not self.requested:
            self.requested, self._at = True, now
        elif now - self._at >= _ONE_REQUEST_SECONDS:
            raise KeyboardInterrupt

    def __enter__(self) -> _StopOnSignal:
        if threading.current_thread() is threading.main_thread():
            for signum in (signal.SIGINT, signal.SIGTERM):
                self._previous[signum] = signal.signal(signum, self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        for signum, handler in self._previous.items():
            # After a stop, a late copy of the same request (`timeout` signals the child, then
            # its group) must not kill the process on its way to exit 130: within the window
            # it is swallowed, later the previous handler acts again.
            signal.signal(signum, self._late(handler) if self.requested else handler)

    def _late(self, previous: object) -> Callable[[int, FrameType | None], None]:
        def handle(signum: int, frame: FrameType | None) -> None:
            if time.monotonic() - self._at < _ONE_REQUEST_SECONDS:
                return
            signal.signal(signum, previous)  # type: ignore[arg-type]
            if callable(previous):
                previous(signum, frame)
            elif previous == signal.SIG_DFL:
                os.kill(os.getpid(), signum)

        return handle


def _progress() -> Progress:
    return Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("running {task.fields[running]}  failed {task.fields[failed]}"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
    )


def summarize(
    store: ResultsStore, total: int, failures: dict[str, str], interrupted: bool
) -> SweepSummary:
    """Return what the store holds of a sweep of `total` runs.

    :param store: the store
    :param total: the runs of the sweep
    :param failures: the last line of each run's error that failed in this invocation
    :param interrupted: whether a signal stopped it
    """
    counts = store.counts()
    return SweepSummary(
        total=total,
        complete=counts["complete"],
        failed=counts["failed"],
        pending=counts["pending"] + counts["running"],
        interrupted=interrupted,
        failures=failures,
    )


def drive(
    store: ResultsStore, todo: Sequence[RunConfig], backend: Backend, total: int
) -> SweepSummary:
    """Run `todo` on a backend, writing each outcome to the store; stop on SIGINT/SIGTERM.

    On a stop (or any exception) the backend is cancelled and its runs put back to pending.

    :param store: the store the runs were planned into
    :param todo: the runs to execute
    :param backend: the backend
    :param total: the runs of the sweep
    :return: what the store holds afterwards
    """
    queue = deque(todo)
    failures: dict[str, str] = {}
    dropped: list[str] = []
    # SB3's own progress bar is the display of an in-process run; rich allows one at a time.
    progress = _progress() if backend.interruptible else None
    stop = _StopOnSignal() if backend.interruptible else None
    with progress or nullcontext(), stop or nullcontext():
        task = None
        if progress is not None:
            # The bar ends where this invocation can get to, so that its ETA is this command's:
            # failed runs without --retry-failed and runs left out by --only-env stay outside.
            done = store.counts()["complete"]
            task = progress.add_task(
                "runs", total=done + len(todo), completed=done, running=0, failed=0
            )
        try:
            while queue or backend.active():
                if stop is not None and stop.requested:
                    _say(progress, "stopping: finished runs are kept, rerun to resume")
                    break
                while queue and len(backend.active()) < backend.capacity:
                    run = queue.popleft()
                    store.start(run.run_id)
                    backend.submit(run)
                for outcome in backend.wait(_POLL_SECONDS):
                    if outcome.records is None and (
                        outcome.error is None or (stop is not None and stop.requested)
                    ):
                        # A run its engine never started, or one whose worker or Ray node
                        # Ctrl-C killed (it reaches the whole process group), did not fail:
                        # it stays to do.
                        dropped.append(outcome.run_id)
                        continue
                    if outcome.records is not None:
                        store.complete(outcome.run_id, outcome.records, outcome.wall_time or 0.0)
                        if progress is not None:
                            progress.advance(task)
                    else:
                        error = outcome.error or "unknown error"
                        store.fail(outcome.run_id, error, outcome.wall_time)
                        failures[outcome.run_id] = error.strip().splitlines()[-1]
                        _say(progress, f"failed {outcome.run_id}: {failures[outcome.run_id]}")
                if progress is not None:
                    progress.update(task, running=len(backend.active()), failed=len(failures))
        finally:
            interrupted = backend.cancel() + dropped
            backend.close()
            with suppress(sqlite3.Error):
                # If the store cannot be written (a full disk), these runs stay "running",
                # which a resumed sweep reruns just the same.
                store.reset(interrupted)
    return summarize(store, total, failures, bool(stop is not None and stop.requested))


def _say(progress: Progress | None, message: str) -> None:
    if progress is not None:
        progress.console.print(message, markup=False)
    else:
        print(message, file=sys.stderr)
