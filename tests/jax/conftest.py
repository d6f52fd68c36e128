from collections.abc import Callable
from typing import Any

import jax
import pytest

from perlin_rl.jax import make_jax_noise
from perlin_rl.jax.block import state_of_process
from perlin_rl.noise import make_noise


@pytest.fixture
def twins() -> Callable[[str, dict], tuple[Any, ...]]:
    """Return a maker of a numpy seeded process (3 envs, 2 dims, seed 7) and its JAX twin.

    It returns (the numpy process, the JAX noise's jitted sample and reset, the JAX state that
    continues the process).
    """

    def make(kind: str, params: dict) -> tuple[Any, ...]:
        process = make_noise(kind, (3, 2), seed=7, **params)
        noise = make_jax_noise(kind, 2, **params)
        state = state_of_process(process)
        return process, jax.jit(noise.sample), jax.jit(noise.reset), state

    return make
