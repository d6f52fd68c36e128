"""A host function served by worker processes, so a batch of MuJoCo steps uses every core.

MuJoCo's Python bindings hold the GIL while they step, so threads cannot share one batch
between cores; processes can. `python -m perlin_rl.envs.host_workers` is the worker.
"""

from __future__ import annotations

import importlib
import json
import os
import signal
import subprocess
import sys
import threading
from collections.abc import Callable
from multiprocessing.connection import Connection
from typing import Any

import numpy as np

HostFunction = Callable[..., tuple[np.ndarray, ...]]
"""Arrays whose first axis is the batch (rows) in, arrays with the same rows out."""


class HostWorkers:
    """`factory()` in each of `workers` processes, one call's rows split between them.

    The workers are plain ``python -m`` processes (not multiprocessing's spawn, which would
    import the caller's main script again), talking over pipes; they start at the first call
    and end with this process. A call's result is the same whatever the number of workers,
    as long as the function treats its rows independently.

    :param factory: ``"module:name"`` of a callable that builds the function in a worker
        (e.g. a class ``"perlin_rl.envs.mujoco_maze.batch:PointBatch"``)
    :param workers: the number of worker processes
    :param kwargs: keyword arguments of `factory`, plain JSON values
    """

    def __init__(self, factory: str, workers: int, **kwargs: Any) -> None:
        if workers < 1:
            raise ValueError(f"workers must be at least 1, got {workers}")
        self.factory = factory
        self.workers = workers
        self.kwargs = json.dumps(kwargs)
        self._conns: list[tuple[Connection, Connection]] = []
        self._processes: list[subprocess.Popen[bytes]] = []
        self._lock = threading.Lock()

    def _start(self) -> None:
        for _ in range(self.workers):
            to_worker_r, to_worker_w = os.pipe()
            from_worker_r, from_worker_w = os.pipe()
            command = [sys.executable, "-m", __name__, str(to_worker_r), str(from_worker_w)]
            process = subprocess.Popen(
                [*command, self.factory, self.kwargs], pass_fds=(to_worker_r, from_worker_w)
            )
            os.close(to_worker_r)
            os.close(from_worker_w)
            self._processes.append(process)
            send = Connection(to_worker_w, readable=False)
            self._conns.append((send, Connection(from_worker_r, writable=False)))

    def __call__(self, *arrays: np.ndarray) -> tuple[np.ndarray, ...]:
        """Split the rows of `arrays` over the workers, run them, and join the results."""
        n = len(arrays[0])
        bounds = np.linspace(0, n, min(self.workers, n) + 1).astype(int)
        with self._lock:
            if not self._conns:
                self._start()
            used = self._conns[: len(bounds) - 1]
            for (send, _), lo, hi in zip(used, bounds[:-1], bounds[1:], strict=True):
                send.send(tuple(a[lo:hi] for a in arrays))
            parts = [receive.recv() for _, receive in used]
        for part in parts:
            if isinstance(part, BaseException):
                raise part
        return tuple(np.concatenate(chunk) for chunk in zip(*parts, strict=True))

    def close(self) -> None:
        """End the workers (they also end when this process does)."""
        with self._lock:
            for send, receive in self._conns:
                send.close()
                receive.close()
            for process in self._processes:
                process.wait(timeout=10)
            self._conns, self._processes = [], []


def _load(factory: str) -> Any:
    module, name = factory.split(":")
    return getattr(importlib.import_module(module), name)


def serve(read_fd: int, write_fd: int, factory: str, kwargs: str = "{}") -> None:
    """Answer calls of `factory()` read from `read_fd` until the caller closes it.

    Signals to the process group (Ctrl-C, `timeout`) are the caller's to handle: the worker
    ignores them and ends when the caller closes its pipe, or exits, also during a call.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    fn = _load(factory)(**json.loads(kwargs))
    receive, send = Connection(read_fd, writable=False), Connection(write_fd, readable=False)
    while True:
        try:
            arrays = receive.recv()
        except EOFError:
            return
        try:
            send.send(fn(*arrays))
        except BrokenPipeError:
            return  # the caller ended during the call (its sweep was stopped): no one to answer
        except Exception as error:  # handed to the caller, which raises it
            send.send(error)


if __name__ == "__main__":
    serve(int(sys.argv[1]), int(sys.argv[2]), *sys.argv[3:5])
