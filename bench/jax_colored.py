"""Benchmark of the JAX colored noise's step: the FFT it skips, and what vmap makes of that.

Pink noise of 1 dimension, 4 envs, a `lax.scan` of 2048 steps of `sample` and `reset` with
episode ends every 999 steps at each env's own time (as a trainer's done flags), side by side
in one process: `PinkNoise.sample` (sequences drawn ahead as spares, redrawn in one FFT when an
env has used its spares up, decided across lanes), the same vmapped without the lanes axis (the
predicate per lane: XLA runs the redraw on every step and selects), a renewal of the used-up
envs' sequences by an FFT on every step (the step before the spares), and restart "never"
(drawn at init and cycled: no FFT). One lane jitted, and 8 lanes vmapped.

Run: ``.venv/bin/python bench/jax_colored.py [--steps 2048] [--lanes 8] [--repeats 3]``.
"""

from __future__ import annotations

import argparse
import platform
import time
from collections.abc import Callable
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp

from machine_info import cpu_name
from perlin_rl.jax import make_jax_noise
from perlin_rl.jax.base import LANES_AXIS
from perlin_rl.jax.colored import ColoredNoise

N_ENVS = 4
EPISODE = 999


class RenewalState(NamedTuple):
    """The state of the renewal by an FFT on every step: key, sequences, next steps."""

    key: jax.Array
    sequences: jax.Array
    steps: jax.Array


def fft_every_step(noise: ColoredNoise) -> tuple[Callable[..., Any], ...]:
    """Return (init, sample, reset) of colored noise renewed by an FFT on every step."""

    def init(key: jax.Array, n: int) -> RenewalState:
        key, draw = jax.random.split(key)
        return RenewalState(key, noise.draw(draw, n), jnp.zeros(n, jnp.int32))

    def sample(state: RenewalState) -> tuple[jax.Array, RenewalState]:
        key, draw = jax.random.split(state.key)
        n = state.steps.shape[0]
        used_up = state.steps >= noise.seq_len
        sequences = jnp.where(used_up[:, None, None], noise.draw(draw, n), state.sequences)
        steps = jnp.where(used_up, 0, state.steps)
        return sequences[jnp.arange(n), steps], RenewalState(key, sequences, steps + 1)

    def reset(state: RenewalState, done: jax.Array) -> RenewalState:
        return state._replace(steps=jnp.where(done, noise.seq_len, state.steps))

    return init, sample, reset


def seconds_per_step(
    step_fns: tuple[Callable[..., Any], ...],
    lanes: int,
    steps: int,
    repeats: int,
    axis_name: str | None = LANES_AXIS,
) -> float:
    """Return the best wall time of one scanned step over `repeats` runs (compile apart)."""
    init, sample, reset = step_fns

    def lane(key: jax.Array) -> jax.Array:
        offset = jax.random.randint(key, (N_ENVS,), 0, EPISODE)

        def step(state: Any, t: jax.Array) -> tuple[Any, jax.Array]:
            eps, state = sample(state)
            return reset(state, (t + offset) % EPISODE == EPISODE - 1), eps[0, 0]

        return jax.lax.scan(step, init(key, N_ENVS), jnp.arange(steps))[1]

    keys = jax.random.split(jax.random.key(0), lanes)
    if lanes > 1:
        program = jax.jit(jax.vmap(lane, axis_name=axis_name))
    else:
        program = jax.jit(lambda k: lane(k[0]))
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
            own = (noise.init, noise.sample, noise.reset)
            rows = [("sample", own, LANES_AXIS)]
            if restart == "episode":
                if lanes > 1:
                    rows.append(("sample, no lanes axis", own, None))
                rows.append(("FFT every step", fft_every_step(noise), LANES_AXIS))
            for name, fns, axis in rows:
                seconds = seconds_per_step(fns, lanes, args.steps, args.repeats, axis)
                print(f"| {lanes} | {seq_len} | {restart} | {name} | {seconds * 1e6:.1f} |")


if __name__ == "__main__":
    main()
