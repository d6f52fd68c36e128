"""The JAX Perlin kinds' k_speed: a constant one bit for bit as before, a schedule as numpy's."""

import hashlib
from collections.abc import Callable

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from perlin_rl.jax import make_jax_noise
from perlin_rl.jax.block import ScheduledState, SeededState, state_of_process
from perlin_rl.jax.perlin import line_offset

# sha256 (first 16 hex digits) of `_episodes`'s float32 bytes, made by the code before k_speed
# schedules existed (commit 5cc6c86).
BEFORE_SCHEDULES = [
    ("perlin", {"k_speed": 0.33}, "c1fdad4423ac7917"),
    ("perlin", {"k_speed": 0.05, "normalize": "quantile"}, "4450d1b87d6d15d9"),
    ("harmonic_perlin", {"octaves": 3, "k_speed": 0.1}, "86c7bf61448cb6c6"),
    ("dirty_perlin", {"k_speed": 0.2}, "19e09a41491627f6"),
    (
        "perlin",
        {"k_speed": 0.33, "restart": "never", "lines": "shared", "field": "perlin-noise"},
        "3b631870689b494c",
    ),
]


def _episodes(kind: str, params: dict) -> np.ndarray:
    # 3 envs x 2 dims from key 7, restarts after steps 40, 95, 130 and 260.
    noise = make_jax_noise(kind, 2, **params)
    state = noise.init(jax.random.key(7), 3)
    sample, reset = jax.jit(noise.sample), jax.jit(noise.reset)
    rows = []
    for t in range(300):
        eps, state = sample(state)
        rows.append(np.asarray(eps))
        if t in (40, 95, 130, 260):
            done = np.zeros(3, bool)
            done[[0] if t % 2 == 0 else [1, 2]] = True
            state = reset(state, jnp.asarray(done))
    return np.stack(rows)


@pytest.mark.parametrize(("kind", "params", "digest"), BEFORE_SCHEDULES)
def test_a_constant_k_speed_gives_the_numbers_of_before_schedules_bit_for_bit(
    kind: str, params: dict, digest: str
) -> None:
    assert hashlib.sha256(_episodes(kind, params).tobytes()).hexdigest()[:16] == digest
    noise = make_jax_noise(kind, 2, **params)
    state = noise.init(jax.random.key(0), 3)
    assert isinstance(state, SeededState)
    assert noise.set_progress(state, jnp.float32(0.5)) is state


@pytest.mark.parametrize("speed", [0.05, 0.19, 0.3300000011920929, 0.9])
def test_a_traced_speeds_offset_is_exact_as_in_float64(speed: float) -> None:
    steps = np.arange(0, 60_000, 7)
    column, fraction = jax.jit(line_offset)(jnp.asarray(steps, jnp.int32), jnp.float32(speed))
    x = steps * float(np.float32(speed))
    np.testing.assert_allclose(np.asarray(column) + np.asarray(fraction), x, rtol=0, atol=1e-6)
    assert np.all((np.asarray(fraction) >= 0) & (np.asarray(fraction) < 1))


SCHEDULES = [
    ("perlin", {"k_speed": "lin_0.05_0.33"}),
    ("perlin", {"k_speed": lambda p: 0.05 + 0.28 * jnp.square(1 - p)}),
    ("harmonic_perlin", {"k_speed": "lin_0.1_0.12", "octaves": 3}),
    ("dirty_perlin", {"k_speed": "lin_0.33_0.05"}),
    ("perlin", {"k_speed": "lin_0.05_0.33", "restart": "never", "lines": "shared"}),
]


@pytest.mark.parametrize(("kind", "params"), SCHEDULES)
def test_a_schedule_gives_numpys_sequence_with_its_speed_changes_and_restarts(
    kind: str, params: dict, twins: Callable[[str, dict], tuple]
) -> None:
    proc, sample, reset, state = twins(kind, params)
    set_progress = jax.jit(make_jax_noise(kind, 2, **params).set_progress)
    assert isinstance(state, ScheduledState)
    worst = 0.0
    for t in range(500):
        if t % 100 == 0:  # a rollout's start: both told the same progress
            proc.set_progress(1 - t / 500)
            state = set_progress(state, jnp.float32(1 - t / 500))
        eps, state = sample(state)
        worst = max(worst, float(np.max(np.abs(np.asarray(eps) - proc.sample()))))
        if t in (150, 351) and params.get("restart") != "never":
            done = np.zeros(3, bool)
            done[[0] if t == 150 else [1, 2]] = True
            state = reset(state, jnp.asarray(done))
            proc.reset(np.flatnonzero(done))
            # The JAX noise draws its own new seeds: take numpy's to compare.
            state = state._replace(seeds=state_of_process(proc).seeds)
    # float32 speeds against float64 ones: 2e-5 to 1.2e-4 measured over 2000 steps.
    assert worst < 2e-4
    assert float(state.speed) == pytest.approx(proc.k_speed, rel=1e-6)


def test_a_schedules_speed_changes_only_at_set_progress_and_restarts_start_at_zero() -> None:
    noise = make_jax_noise("perlin", 1, k_speed="lin_0.1_0.3")
    state = noise.init(jax.random.key(0), 2)
    assert float(state.speed) == pytest.approx(0.1)
    sample = jax.jit(noise.sample)
    for _ in range(10):
        _, state = sample(state)
    state = jax.jit(noise.set_progress)(state, jnp.float32(0.0))
    column, fraction = noise.position(state)
    np.testing.assert_allclose(np.asarray(column) + np.asarray(fraction), 1.0, atol=1e-6)
    _, state = sample(state)
    column, fraction = noise.position(state)
    np.testing.assert_allclose(np.asarray(column) + np.asarray(fraction), 1.3, atol=1e-6)
    state = noise.reset(state, jnp.asarray([True, False]))
    assert np.asarray(state.steps).tolist() == [0, 11] and float(state.speed) == pytest.approx(0.3)
    column, fraction = noise.position(state)
    np.testing.assert_allclose(np.asarray(column) + np.asarray(fraction), [0.0, 1.3], atol=1e-6)
    with pytest.raises(ValueError, match="has no values"):
        noise.values(state.seeds, state.steps)


def test_a_schedules_bad_forms_are_the_numpy_cores_errors() -> None:
    with pytest.raises(ValueError, match=r"k_speed must be one of: .*; got 'lin_0\.1'"):
        make_jax_noise("perlin", 2, k_speed="lin_0.1")
    with pytest.raises(ValueError, match=r"octave 2\) 'lin_0.1_0.3' passes the integer 1"):
        make_jax_noise("harmonic_perlin", 2, k_speed="lin_0.1_0.3")
