import jax
import jax.numpy as jnp
import numpy as np
import pytest

from perlin_rl.jax import NoiseSwitch, make_jax_noise
from perlin_rl.jax.base import LANES_AXIS


def _run(kind: str, n_envs: int, steps: int, every: int, **params: object) -> np.ndarray:
    noise = make_jax_noise(kind, 2, **params)

    def step(state: object, t: jax.Array) -> tuple[object, jax.Array]:
        eps, state = noise.sample(state)
        return noise.reset(state, jnp.full(n_envs, t % every == every - 1)), eps

    _, eps = jax.jit(lambda s: jax.lax.scan(step, s, jnp.arange(steps)))(
        noise.init(jax.random.key(0), n_envs)
    )
    return np.asarray(eps)


@pytest.mark.parametrize(
    ("kind", "params", "lag1"),
    [("pink", {"seq_len": 200}, 0.6), ("halfbeta", {"seq_len": 200}, 0.2), ("ou", {}, 0.99)],
)
def test_unit_variance_and_correlation(kind: str, params: dict, lag1: float) -> None:
    # 200 envs x 2 dims x 300 steps in 4000 episodes of 30 steps (OU's are nearly constant,
    # so the std of the mean square is about sqrt(2 / 4000) = 0.022): 3.5 sigma bounds.
    x = _run(kind, 200, 300, 30, **params)
    assert abs(x.mean()) < 0.06
    assert abs(np.mean(x**2) - 1) < 0.08
    within = np.arange(299) % 30 != 29  # pairs of steps of one episode
    r = np.mean((x[1:] * x[:-1])[within])
    assert r > lag1


def test_ou_restart_redraws_only_ended_envs() -> None:
    noise = make_jax_noise("ou", 3)
    state = noise.init(jax.random.key(1), 4)
    done = jnp.array([True, False, True, False])
    after = noise.reset(state, done)
    assert np.array_equal(np.any(np.asarray(after.x) != np.asarray(state.x), axis=1), done)


def test_switch_gives_each_lane_its_own_noise() -> None:
    branches = (make_jax_noise("perlin", 2), make_jax_noise("white", 2))
    switch = NoiseSwitch(branches)

    def lane(index: jax.Array) -> jax.Array:
        state = switch.init(jax.random.key(5), 3, index)
        first, state = switch.sample(state)
        second, _ = switch.sample(state)
        return jnp.stack([first, second])

    out = np.asarray(jax.jit(jax.vmap(lane))(jnp.arange(2)))
    # Each lane draws its branch's noise from the lane's key itself, as the noise alone would
    # (whatever other branches the switch holds).
    for i, noise in enumerate(branches):
        expected, _ = jax.jit(lambda k, n=noise: n.sample(n.init(k, 3)))(jax.random.key(5))
        np.testing.assert_array_equal(out[i, 0], np.asarray(expected))
    assert not np.array_equal(out[0], out[1])


def _colored_lane(noise: object, every: jax.Array, steps: int) -> jax.Array:
    """Noise of 3 envs whose episodes end every `every` steps (a different length per lane)."""

    def step(state: object, t: jax.Array) -> tuple[object, jax.Array]:
        eps, state = noise.sample(state)
        return noise.reset(state, jnp.full(3, t % every == every - 1)), eps

    return jax.lax.scan(step, noise.init(jax.random.key(7), 3), jnp.arange(steps))[1]


def test_colored_episodes_are_a_function_of_key_env_and_index_whatever_the_lanes() -> None:
    # seq_len 40: 32 spares per env, so episodes of 3 steps use them up every 96 steps and
    # 400 steps redraw them four times, at times that the lanes beside decide.
    noise = make_jax_noise("pink", 1, seq_len=40)
    assert noise.n_spares == 32
    alone = np.asarray(jax.jit(lambda: _colored_lane(noise, jnp.int32(3), 400))())
    lanes = jax.jit(jax.vmap(lambda e: _colored_lane(noise, e, 400), axis_name=LANES_AXIS))(
        jnp.array([3, 2, 50])
    )
    np.testing.assert_array_equal(np.asarray(lanes)[0], alone)
    # Env 1's episode 100 (steps 300-302) is its sequence 100, drawn from (key, 1, 100) alone.
    expected = noise.sequences_of(jax.random.key(7), jnp.array([100, 100, 100]), 1)[1, 0, :3]
    np.testing.assert_allclose(alone[300:303, 1], np.asarray(expected), rtol=1e-6)
