"""The jax backend: every run of a sweep trained by the jax engine in one spawned process.

The engine (`engines.jax_engine`) groups the runs into its vmapped programs; this backend hands
each call's runs back to the sweep driver as the call ends.
"""

from __future__ import annotations

import multiprocessing
import sys
import traceback
from collections.abc import Callable, Sequence
from multiprocessing.connection import Connection, wait
from typing import Any

from perlin_rl.experiments.config.run_config import RunConfig
from perlin_rl.experiments.config.sweep_config import SweepConfig
from perlin_rl.experiments.engines.jax_engine import (
    Message,
    one_xla_device_per_core,
    train_programs,
)
from perlin_rl.experiments.sweep.execution import Outcome, become_worker

ProgramsFn = Callable[[SweepConfig, Sequence[RunConfig], Callable[[Message], None]], None]


def _serve(
    conn: Connection, programs: ProgramsFn, config: SweepConfig, runs: list[RunConfig]
) -> None:
    # The engine's process: XLA set up before jax is imported here, every message to the driver.
    become_worker()
    one_xla_device_per_core()
    try:
        programs(config, runs, conn.send)
    except Exception:
        conn.send(("error", traceback.format_exc()))
    finally:
        conn.close()


class JaxBackend:
    """Trains every submitted run in one spawned process, returning each call's runs as it ends.

    The driver's stop (Ctrl-C, SIGTERM) kills that process, compiling or training; its
    finished calls are kept. If it raises or dies, the runs of the call it was compiling or
    training fail, and the runs no call had started go back to the driver as not run (they
    stay pending in the store, so a resumed sweep trains them without `--retry-failed`).

    :param config: the sweep
    :param programs: the function that trains the runs in the process (a module-level one)
    """

    # Every run is handed over at once: the engine groups them into its programs.
    capacity = sys.maxsize
    interruptible = True

    def __init__(self, config: SweepConfig, programs: ProgramsFn = train_programs) -> None:
        self._config, self._programs = config, programs
        self._runs: dict[str, RunConfig] = {}
        self._started: set[str] = set()
        self._process: Any = None
        self._conn: Connection | None = None

    def submit(self, config: RunConfig) -> None:
        """Queue a run; the engine's process starts at the first `wait`."""
        self._runs[config.run_id] = config

    def active(self) -> list[str]:
        """Return the runs not yet returned."""
        return list(self._runs)

    def _start(self) -> None:
        context = multiprocessing.get_context("spawn")
        receiver, sender = context.Pipe(duplex=False)
        runs = list(self._runs.values())
        self._process = context.Process(
            target=_serve, args=(sender, self._programs, self._config, runs), name="jax-engine"
        )
        self._process.start()
        sender.close()
        self._conn = receiver

    def wait(self, timeout: float) -> list[Outcome]:
        """Return the runs of calls that ended; once the process ended, the rest (see the class)."""
        if not self._runs:
            return []
        if self._process is None:
            self._start()
        assert self._conn is not None
        outcomes: list[Outcome] = []
        error = None
        wait([self._conn, self._process.sentinel], timeout)
        # Read before draining: a process that had ended has all its messages in the pipe.
        ended = not self._process.is_alive()
        try:
            while self._conn.poll():
                message = self._conn.recv()
                if message[0] == "say":
                    print(message[1], file=sys.stderr, flush=True)
                elif message[0] == "start":
                    self._started.update(message[1])
                elif message[0] == "done":
                    _, run_id, records, seconds = message
                    self._runs.pop(run_id, None)
                    outcomes.append(Outcome(run_id, records, None, seconds))
                else:
                    error = message[1]
        except (EOFError, OSError):
            ended = True
        if error is not None or ended:
            self._process.join()
            code = self._process.exitcode
            error = error or f"the jax engine's process ended (exit code {code}) during this run"
            outcomes += [
                Outcome(run_id, None, error if run_id in self._started else None, None)
                for run_id in self._runs
            ]
            self._runs.clear()
        return outcomes

    def cancel(self) -> list[str]:
        """Kill the engine's process and return the runs it had not returned."""
        ids = list(self._runs)
        if self._process is not None:
            self._process.kill()
            self._process.join()
        self._runs.clear()
        return ids

    def close(self) -> None:
        """Kill the engine's process if it still runs; close its pipe."""
        self.cancel()
        if self._conn is not None:
            self._conn.close()
