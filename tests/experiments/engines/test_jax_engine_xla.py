"""The jax engine's XLA set-up: one CPU device per core, the user's flags kept."""

import os

from perlin_rl.experiments.engines.jax_engine import HOST_DEVICES_FLAG, one_xla_device_per_core


def test_the_engine_sets_its_devices_and_keeps_the_users(monkeypatch):
    monkeypatch.setenv("XLA_FLAGS", "--xla_cpu_use_thunk_runtime=true")
    one_xla_device_per_core()
    cores = len(os.sched_getaffinity(0))
    assert os.environ["XLA_FLAGS"].split() == [
        "--xla_cpu_use_thunk_runtime=true",
        f"{HOST_DEVICES_FLAG}={cores}",
    ]
    monkeypatch.setenv("XLA_FLAGS", f"{HOST_DEVICES_FLAG}=3")
    one_xla_device_per_core()
    assert os.environ["XLA_FLAGS"] == f"{HOST_DEVICES_FLAG}=3"
