from __future__ import annotations

import os
import subprocess
import sys
from multiprocessing.connection import Connection
from pathlib import Path

import numpy as np


def test_a_worker_whose_caller_ends_during_a_call_ends_quietly() -> None:
    # A stopped jax sweep kills the process that called the workers, mid-call.
    to_worker_r, to_worker_w = os.pipe()
    from_worker_r, from_worker_w = os.pipe()
    path = os.pathsep.join([str(Path(__file__).parent), *sys.path])
    worker = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "perlin_rl.envs.host_workers",
            str(to_worker_r),
            str(from_worker_w),
            "slow_host_function:Slow",
        ],
        pass_fds=(to_worker_r, from_worker_w),
        env={**os.environ, "PYTHONPATH": path},
        stderr=subprocess.PIPE,
        text=True,
    )
    os.close(to_worker_r)
    os.close(from_worker_w)
    send = Connection(to_worker_w, readable=False)
    receive = Connection(from_worker_r, writable=False)
    send.send((np.zeros(3),))
    # The caller goes away before the answer: both its ends of the pipes close.
    send.close()
    receive.close()
    _, err = worker.communicate(timeout=60)
    assert worker.returncode == 0
    assert "Traceback" not in err
