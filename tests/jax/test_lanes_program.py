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


def test_each_device_steps_its_own_lanes_one_step_after_the_other(report: dict) -> None:
    # Which XLA thread serves a device is the runtime's choice (on a busy 2-core machine one
    # thread has served both devices in turn); what the host side relies on is that each
    # device calls with its own lanes only, one step after the other.
    def second_entries(x: float) -> list[float]:
        steps = []
        for _ in range(3):
            steps.append(x)
            x = math.tanh(1.5 * x)
        return steps

    calls = report["calls"]
    by_device = {device: [rows for d, rows in calls if d == device] for device in (0, 1)}
    for device, lanes in ((0, (0.0, 0.1)), (1, (0.2, 0.3))):
        want = [list(rows) for rows in zip(*(second_entries(x) for x in lanes), strict=True)]
        np.testing.assert_allclose(by_device[device], want, rtol=1e-6, err_msg=str(device))
    assert len(calls) == 6


def test_the_lanes_results_are_the_host_steps(report: dict) -> None:
    def lane(x: float) -> float:
        for _ in range(3):
            x = math.tanh(0.5 * x + x)
        return x

    want = [[lane(1.0), lane(i / 10), lane(1.0)] for i in range(4)]
    np.testing.assert_allclose(report["result"], want, rtol=1e-6)
