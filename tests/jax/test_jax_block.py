from collections.abc import Callable

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from perlin_rl.jax import make_jax_noise
from perlin_rl.jax.block import state_of_process
from perlin_rl.jax.perlin import line_position

KINDS = [
    ("perlin", {"k_speed": 0.33}),
    ("perlin", {"k_speed": 0.05, "normalize": "quantile"}),
    ("harmonic_perlin", {"octaves": 3, "k_speed": 0.1}),
    ("dirty_perlin", {"dirty_ratio": 1 / 3}),
]


@pytest.mark.parametrize("k_speed", [0.33, 0.05, 0.1, 1 / 3])
def test_line_position_is_the_float64_one(k_speed: float) -> None:
    steps = np.arange(0, 60_000, 7)
    column, fraction = line_position(jnp.asarray(steps, jnp.int32), k_speed)
    x = steps * k_speed
    np.testing.assert_allclose(np.asarray(column) + np.asarray(fraction), x, rtol=0, atol=1e-6)
    assert np.all((np.asarray(fraction) >= 0) & (np.asarray(fraction) < 1))


@pytest.mark.parametrize(("kind", "params"), KINDS)
def test_same_episode_seeds_give_numpy_values_with_restarts(
    kind: str, params: dict, twins: Callable[[str, dict], tuple]
) -> None:
    n_envs = 3
    proc, sample, reset, state = twins(kind, params)
    ends = {40: [0], 95: [1, 2], 130: [0, 2]}
    for t in range(200):
        eps, state = sample(state)
        np.testing.assert_allclose(np.asarray(eps), proc.sample(), rtol=0, atol=2e-5)
        if t in ends:
            done = np.zeros(n_envs, bool)
            done[ends[t]] = True
            before = state
            state = reset(state, jnp.asarray(done))
            # The restart is a pure function of the done flags: ended envs at step 0 with
            # new seeds, the others untouched.
            assert np.array_equal(np.asarray(state.steps), np.where(done, 0, before.steps))
            changed = state.seeds.to_numpy() != before.seeds.to_numpy()
            assert np.array_equal(changed.any(axis=1), done)
            proc.reset(ends[t])
            state = state_of_process(proc)


def test_white_is_iid_standard_normal() -> None:
    noise = make_jax_noise("white", 4)
    state = noise.init(jax.random.key(3), 500)
    _, eps = jax.jit(lambda s: jax.lax.scan(lambda s, _: noise.sample(s)[::-1], s, None, 40))(state)
    x = np.asarray(eps)  # 80,000 values: the std of the mean is 0.0035
    assert abs(x.mean()) < 0.02 and abs(x.std() - 1) < 0.02
    assert abs(np.corrcoef(x[1:].ravel(), x[:-1].ravel())[0, 1]) < 0.02


def test_bad_parameters_are_rejected_with_the_allowed_ones() -> None:
    with pytest.raises(ValueError, match="choose one of"):
        make_jax_noise("perlinn", 2)
    with pytest.raises(
        ValueError, match="does not take 'beta'; choose one of: k_speed, k_offset, normalize"
    ):
        make_jax_noise("perlin", 2, beta=1.0)
    with pytest.raises(ValueError, match="k_speed must not be an integer"):
        make_jax_noise("perlin", 2, k_speed=1.0)
