import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from flax import linen as nn

from perlin_rl.jax.ppo.networks import (
    Actor,
    Critic,
    gaussian_entropy,
    gaussian_log_prob,
    householder_q,
    orthogonal,
    sharp_softplus,
)
from perlin_rl.jax.ppo.trainer import ppo_settings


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


def test_sharp_softplus_is_torchs() -> None:
    import torch as th

    from perlin_rl.policy_std import SOFTPLUS_BETA, SOFTPLUS_THRESHOLD

    x = np.linspace(-2.0, 2.0, 4001, dtype=np.float32)
    torch_softplus = th.nn.Softplus(beta=SOFTPLUS_BETA, threshold=SOFTPLUS_THRESHOLD)
    expected = torch_softplus(th.from_numpy(x)).numpy()
    np.testing.assert_allclose(np.asarray(sharp_softplus(jnp.asarray(x))), expected, atol=1e-6)
    # The gradient stays finite where `where` drops the exponential's branch.
    assert np.isfinite(
        np.asarray(jax.grad(lambda v: sharp_softplus(v).sum())(jnp.asarray(x)))
    ).all()


def test_softplus_actor_starts_at_the_initial_std_in_every_state() -> None:
    obs = jax.random.normal(jax.random.key(1), (256, 3))
    params = jax.jit(Actor(2, std="softplus").init)(jax.random.key(0), obs[:1])
    head = params["params"]["std_net"]
    assert np.array_equal(np.asarray(head["bias"]), np.zeros(2))
    zeroed = {"params": {**params["params"], "std_net": jax.tree.map(jnp.zeros_like, head)}}
    # The preset's initial std (table 1's 1.0), and another; the offset is no parameter.
    for log_std_init in (ppo_settings()["log_std_init"], math.log(0.5)):
        initial = math.exp(log_std_init)
        apply = jax.jit(Actor(2, std="softplus", log_std_init=log_std_init).apply)
        _, log_std = apply(params, obs)
        assert log_std.shape == (256, 2)
        # std = Linear(latent) + initial + 1e-6 while above 0.2: |W latent| <= 0.01 |latent|
        # (orthogonal W of gain 0.01), and the tanh latent of 64 units has |latent| <= 8.
        assert np.all(np.abs(np.exp(np.asarray(log_std)) - initial) <= 0.01 * 8)
        # With the layer zeroed, the std is exactly the initial std plus the epsilon.
        _, log_std = apply(zeroed, obs)
        np.testing.assert_allclose(np.exp(np.asarray(log_std)), initial + 1e-6, rtol=1e-6)


def test_per_state_log_prob_and_entropy_are_the_gaussian_formulas() -> None:
    rng = np.random.default_rng(0)
    mean, log_std, action = (rng.normal(size=(5, 3)).astype(np.float32) for _ in range(3))
    std = np.exp(log_std.astype(np.float64))
    density = np.exp(-0.5 * ((action - mean) / std) ** 2) / (std * math.sqrt(2 * math.pi))
    got = gaussian_log_prob(jnp.asarray(mean), jnp.asarray(log_std), jnp.asarray(action))
    np.testing.assert_allclose(np.asarray(got), np.log(density).sum(axis=-1), rtol=1e-5)
    entropy = np.sum(0.5 * np.log(2 * math.pi * math.e * std**2), axis=-1)
    np.testing.assert_allclose(
        np.asarray(gaussian_entropy(jnp.asarray(log_std))), entropy, rtol=1e-5
    )
    # A state-free std (d,) broadcasts against every state, and its entropy is one number.
    shared = gaussian_log_prob(jnp.asarray(mean), jnp.asarray(log_std[0]), jnp.asarray(action))
    rows = gaussian_log_prob(
        jnp.asarray(mean), jnp.asarray(np.tile(log_std[0], (5, 1))), jnp.asarray(action)
    )
    np.testing.assert_allclose(np.asarray(shared), np.asarray(rows), rtol=1e-6)
    assert gaussian_entropy(jnp.asarray(log_std[0])).shape == ()


def test_the_vmapped_softplus_actor_calls_no_lapack() -> None:
    obs = jnp.zeros((1, 2))
    lowered = jax.jit(jax.vmap(lambda k: Actor(1, std="softplus").init(k, obs))).lower(
        jax.random.split(jax.random.key(0), 4)
    )
    assert "custom_call" not in lowered.as_text()


def test_an_unknown_std_is_refused_with_the_allowed_ones() -> None:
    with pytest.raises(ValueError, match="unknown std 'exp'; choose one of: sb3, softplus"):
        Actor(1, std="exp").init(jax.random.key(0), jnp.zeros((1, 2)))
