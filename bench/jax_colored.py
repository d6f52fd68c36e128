"""Benchmark of the JAX colored noise's step: the FFT it skips, and what vmap makes of that.

Pink noise of 1 dimension, 4 envs, a `lax.scan` of 2048 steps of `sample` and `reset` with
episode ends every 999 steps at each env's own time (as a trainer's done flags), side by side
in one process: `PinkNoise.sample` (its renewal FFT behind a `lax.cond` on "any sequence used
up"), the same step with the FFT on every step (the sample before the cond), and restart
"never" (sequences drawn at init and cycled: no FFT). One lane jitted, and 8 lanes vmapped
(there the cond's predicate is batched, so XLA runs both branches).
Run: ``.venv/bin/python bench/jax_colored.py [--steps 2048] [--lanes 8] [--repeats 3]``.
"""

from __future__ import annotations

import argparse
import platform
import time
from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp

from machine_info import cpu_name
from perlin_rl.jax import make_jax_noise
from perlin_rl.jax.colored import ColoredNoise, ColoredState

N_ENVS = 4
EPISODE = 999


def fft_every_step(noise: ColoredNoise) -> Callable[[ColoredState], tuple[jax.Array, Any]]:
    """Return the colored step that draws new sequences (one FFT) on every step."""

    def sample(state: ColoredState) -> tuple[jax.Array, ColoredState]:
        key, draw = jax.random.split(state.key)
        n = state.steps.shape[0]
        used_up = state.steps >= noise.seq_len
        fresh = noise.draw(draw, n)
        sequences = jnp.where(used_up[:, None, None], fresh, state.sequences)
        steps = jnp.where(used_up, 0, state.steps)
        return sequences[jnp.arange(n), steps], ColoredState(key, sequences, steps + 1)

    return sample


def seconds_per_step(
    noise: ColoredNoise, sample: Callable[..., Any], lanes: int, steps: int, repeats: int
) -> float:
    """Return the best wall time of one scanned step over `repeats` runs (compile apart)."""

    def lane(key: jax.Array) -> jax.Array:
        offset = jax.random.randint(key, (N_ENVS,), 0, EPISODE)

        def step(state: Any, t: jax.Array) -> tuple[Any, jax.Array]:
            eps, state = sample(state)
            return noise.reset(state, (t + offset) % EPISODE == EPISODE - 1), eps[0, 0]

        return jax.lax.scan(step, noise.init(key, N_ENVS), jnp.arange(steps))[1]

    keys = jax.random.split(jax.random.key(0), lanes)
    program = jax.jit(jax.vmap(lane)) if lanes > 1 else jax.jit(lambda k: lane(k[0]))
    jax.block_until_ready(program(keys))
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        jax.block_until_ready(program(keys))
        best = min(best, time.perf_counter() - start)
    return best / steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2048)
    parser.add_argument("--lanes", type=int, default=8)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(f"{cpu_name()}, Python {platform.python_version()}, jax {jax.__version__}")
    print("| lanes | seq_len | restart | step | us per step (all lanes) |")
    print("| --- | --- | --- | --- | --- |")
    for lanes in (1, args.lanes):
        for seq_len, restart in ((1000, "episode"), (16384, "episode"), (16384, "never")):
            noise = make_jax_noise("pink", 1, seq_len=seq_len, restart=restart)
            steps = [("sample", noise.sample)]
            if restart == "episode":
                steps.append(("FFT every step", fft_every_step(noise)))
            for name, sample in steps:
                seconds = seconds_per_step(noise, sample, lanes, args.steps, args.repeats)
                print(f"| {lanes} | {seq_len} | {restart} | {name} | {seconds * 1e6:.1f} |")


if __name__ == "__main__":
    main()
