"""`lanes_program` on two XLA CPU devices, with a host step per device: prints a JSON report.

Run as `python two_device_lanes.py` (it sets XLA's flags before jax starts): the compiled
program's collective ops, each host call's device and rows, and the result.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Callable

os.environ["XLA_FLAGS"] = "--xla_force_host_platform_device_count=2"

import jax
import jax.numpy as jnp
import numpy as np

from perlin_rl.jax.base import any_across_lanes
from perlin_rl.jax.envs.host_physics import host_call
from perlin_rl.jax.ppo.trainer import lanes_program

calls: list[tuple[int, list[float]]] = []
"""Each host call: the device it served and the rows' second entries."""


def host_step(device: int) -> Callable[[np.ndarray], tuple[np.ndarray]]:
    """Return the device's host step: halve the rows, and log which device called with which."""

    def step(x: np.ndarray) -> tuple[np.ndarray]:
        calls.append((device, x[:, 1].tolist()))
        return (x * 0.5,)

    return step


def lane(x: jax.Array) -> jax.Array:
    """Three steps of one lane through the host, with a branch taken across the lanes."""

    def step(carry: jax.Array, _: None) -> tuple[jax.Array, None]:
        (y,) = host_call(host_step, (jax.ShapeDtypeStruct(carry.shape, carry.dtype),), carry)
        y = jax.lax.cond(any_across_lanes(y[0] > 100.0), lambda v: v * 0.0, lambda v: v, y)
        return jnp.tanh(y + carry), None

    return jax.lax.scan(step, x, None, length=3)[0]


if __name__ == "__main__":
    lanes = np.stack([np.ones(4), np.arange(4.0) / 10.0, np.ones(4)], axis=1)  # [1, i/10, 1]
    compiled = lanes_program(lane, jax.local_devices()).lower(lanes).compile()
    ops = r"\b(all-reduce|all-gather|all-to-all|collective-permute|reduce-scatter)\b"
    found = sorted(set(re.findall(ops, compiled.as_text())))
    out = np.asarray(compiled(lanes))
    print(json.dumps({"collectives": found, "calls": calls, "result": out.tolist()}))
