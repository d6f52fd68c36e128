"""The jax engine's XLA set-up: one CPU device per core, patient at collectives."""

import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from perlin_rl.experiments.engines.jax_engine import (
    COLLECTIVE_TIMEOUT_FLAG,
    COLLECTIVE_TIMEOUT_SECONDS,
    HOST_DEVICES_FLAG,
    one_xla_device_per_core,
    with_patient_collectives,
)

SLOW_STEP = Path(__file__).with_name("slow_host_step.py")


def test_the_engine_sets_its_devices_and_patience_and_keeps_the_users(monkeypatch):
    monkeypatch.setenv("XLA_FLAGS", "--xla_cpu_use_thunk_runtime=true")
    one_xla_device_per_core()
    flags = os.environ["XLA_FLAGS"].split()
    cores = len(os.sched_getaffinity(0))
    assert flags == [
        "--xla_cpu_use_thunk_runtime=true",
        f"{HOST_DEVICES_FLAG}={cores}",
        f"{COLLECTIVE_TIMEOUT_FLAG}={COLLECTIVE_TIMEOUT_SECONDS}",
    ]
    mine = f"{HOST_DEVICES_FLAG}=3 {COLLECTIVE_TIMEOUT_FLAG}=5"
    monkeypatch.setenv("XLA_FLAGS", mine)
    one_xla_device_per_core()
    assert os.environ["XLA_FLAGS"] == mine
    assert with_patient_collectives("") == f"{COLLECTIVE_TIMEOUT_FLAG}={COLLECTIVE_TIMEOUT_SECONDS}"


@pytest.mark.slow
def test_a_slow_host_step_delays_the_program_instead_of_aborting_it():
    # XLA warns after 20 s at a collective and aborts the process its timeout later: with 2 s,
    # a 25 s host step kills the program; with the engine's flags it waits and finishes.
    step_seconds = "25"

    def start(flags: str) -> subprocess.Popen:
        env = {**os.environ, "XLA_FLAGS": flags, "JAX_PLATFORMS": "cpu"}
        command = [sys.executable, str(SLOW_STEP), step_seconds]
        return subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)

    impatient = start(f"{HOST_DEVICES_FLAG}=2 {COLLECTIVE_TIMEOUT_FLAG}=2")
    patient = start(with_patient_collectives(f"{HOST_DEVICES_FLAG}=2"))
    out, err = patient.communicate(timeout=300)
    assert patient.returncode == 0, err.decode()[-2000:]
    c = 1.0
    for _ in range(3):
        c = math.tanh(1.5 * c)  # a step: tanh(x / 2 + x)
    assert float(out.decode().split()[-1]) == pytest.approx(12 * c, rel=1e-5)
    _, err = impatient.communicate(timeout=300)
    assert impatient.returncode != 0
    assert "Termination timeout" in err.decode()
