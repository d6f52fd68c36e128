"""A two-device program whose first host step takes SECONDS: `python slow_host_step.py SECONDS`.

The lanes are sharded over two XLA CPU devices and step through a `pure_callback`, as the jax
engine's host envs do; the other device waits for the slow step at a collective. Prints the
result's sum when the program survives the wait.
"""

from __future__ import annotations

import sys
import time

import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import Mesh, NamedSharding, PartitionSpec

calls = 0


def host_step(x: np.ndarray) -> np.ndarray:
    """Halve the rows; the first call first sleeps for the command line's seconds."""
    global calls
    calls += 1
    if calls == 1:
        time.sleep(float(sys.argv[1]))
    return np.asarray(x) * 0.5


def lane(x: jax.Array) -> jax.Array:
    """Three steps of one lane through the host."""

    def step(carry: jax.Array, _: None) -> tuple[jax.Array, None]:
        shape = jax.ShapeDtypeStruct(carry.shape, carry.dtype)
        y = jax.pure_callback(host_step, shape, carry, vmap_method="broadcast_all")
        return jnp.tanh(y + carry), None

    return jax.lax.scan(step, x, None, length=3)[0]


if __name__ == "__main__":
    sharding = NamedSharding(Mesh(np.array(jax.devices()), ("lanes",)), PartitionSpec("lanes"))
    program = jax.jit(jax.vmap(lane), in_shardings=sharding, out_shardings=sharding)
    print(float(np.asarray(program(jnp.ones((4, 3)))).sum()))
