import jax
import jax.numpy as jnp
import numpy as np

from perlin_rl.jax import hashing as jh
from perlin_rl.noise import hashing as nh


def _u64(values: np.ndarray) -> jh.U64:
    return jh.U64.from_numpy(values)


def test_u64_round_trip_and_random_draws() -> None:
    values = np.random.default_rng(0).integers(0, 2**64, size=100, dtype=np.uint64)
    assert np.array_equal(_u64(values).to_numpy(), values)
    drawn = jh.random_u64(jax.random.key(0), (1000,)).to_numpy()
    assert len(np.unique(drawn)) == 1000
    # Both halves are used: the top bit is set about half of the time.
    assert 400 < np.sum(drawn >> np.uint64(63)) < 600


def test_mix64_and_chains_are_bit_exact() -> None:
    rng = np.random.default_rng(1)
    seeds = rng.integers(0, 2**64, size=2000, dtype=np.uint64)
    assert np.array_equal(jh.mix64(_u64(seeds)).to_numpy(), nh.mix64(seeds.copy()))
    coordinates = rng.integers(-(2**31), 2**31, size=2000)
    expected = nh.chain(nh.seed_key(seeds), coordinates)
    got = jax.jit(jh.chain)(jh.seed_key(_u64(seeds)), jnp.asarray(coordinates, jnp.int32))
    assert np.array_equal(got.to_numpy(), expected)


def test_angles_and_normals_match_the_numpy_core() -> None:
    keys = np.random.default_rng(2).integers(0, 2**64, size=5000, dtype=np.uint64)
    np.testing.assert_array_equal(
        np.asarray(jh.unit_angle(_u64(keys))), nh.unit_angle(keys, np.float32)
    )
    first, second = nh.standard_normal_pair(keys, np.float32)
    got_first, got_second = jh.standard_normal_pair(_u64(keys))
    np.testing.assert_allclose(np.asarray(got_first), first, rtol=0, atol=5e-6)
    np.testing.assert_allclose(np.asarray(got_second), second, rtol=0, atol=5e-6)
