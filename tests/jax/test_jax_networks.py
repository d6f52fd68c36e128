import jax
import jax.numpy as jnp
import numpy as np
import pytest
from flax import linen as nn

from perlin_rl.jax.ppo.networks import Actor, Critic, householder_q, orthogonal


@pytest.mark.parametrize("shape", [(2, 64), (64, 64), (64, 1), (7, 3), (3, 7)])
def test_orthogonal_init_is_flaxs_matrix_without_lapack(shape: tuple[int, int]) -> None:
    keys = jax.random.split(jax.random.key(11), 8)
    ours = jax.jit(jax.vmap(lambda k: orthogonal(1.4)(k, shape)))
    flax = jax.jit(jax.vmap(lambda k: nn.initializers.orthogonal(1.4)(k, shape)))
    # Two backward-stable QRs of one Gaussian matrix in float32 agree to a few hundred ulps
    # (the gap grows with the matrix's condition number; 64 x 64 is the worst here).
    np.testing.assert_allclose(ours(keys), flax(keys), atol=2e-4)
    assert "custom_call" not in ours.lower(keys).as_text()


def test_householder_q_has_orthonormal_columns_and_rebuilds_the_matrix() -> None:
    z = jax.random.normal(jax.random.key(3), (64, 5))
    q = householder_q(z)
    np.testing.assert_allclose(q.T @ q, np.eye(5), atol=1e-5)
    r = q.T @ z
    # z = Q R with R upper triangular and a positive diagonal.
    np.testing.assert_allclose(q @ r, z, atol=1e-4)
    assert np.all(np.diag(r) > 0) and np.allclose(np.tril(r, -1), 0, atol=1e-4)


def test_the_vmapped_network_init_calls_no_lapack() -> None:
    # LAPACK's batched QR waits inside XLA CPU's intra-op pool for slices run in that pool;
    # the actor's and critic's at once hang a 2-thread pool (docs/jax.md, "Lanes per call").
    obs = jnp.zeros((1, 2))

    def init(key: jax.Array) -> object:
        a, c = jax.random.split(key)
        return Actor(1).init(a, obs), Critic().init(c, obs)

    lowered = jax.jit(jax.vmap(init)).lower(jax.random.split(jax.random.key(0), 100))
    assert "custom_call" not in lowered.as_text()
