"""`lanes_program` on two CPU devices: no collective, each device's host steps its own."""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

SCRIPT = Path(__file__).with_name("two_device_lanes.py")


@pytest.fixture(scope="module")
def report() -> dict:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    env.pop("XLA_FLAGS", None)
    done = subprocess.run(
        [sys.executable, str(SCRIPT)], env=env, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.splitlines()[-1])


def test_the_devices_never_wait_for_each_other(report: dict) -> None:
    # No collective op: a slow host step on one device cannot stall (or abort) another.
    assert report["collectives"] == []


def test_each_device_steps_its_own_lanes_from_its_own_thread(report: dict) -> None:
    calls = report["calls"]
    assert sorted(device for device, _, _ in calls) == [0, 0, 0, 1, 1, 1]
    threads = {device: {thread for d, thread, _ in calls if d == device} for device in (0, 1)}
    assert len(threads[0]) == 1 and len(threads[1]) == 1 and threads[0] != threads[1]
    first = {device: rows for device, _, rows in reversed(calls)}  # each device's first call
    assert first[0] == pytest.approx([0.0, 0.1]) and first[1] == pytest.approx([0.2, 0.3])


def test_the_lanes_results_are_the_host_steps(report: dict) -> None:
    def lane(x: float) -> float:
        for _ in range(3):
            x = math.tanh(0.5 * x + x)
        return x

    want = [[lane(1.0), lane(i / 10), lane(1.0)] for i in range(4)]
    np.testing.assert_allclose(report["result"], want, rtol=1e-6)
