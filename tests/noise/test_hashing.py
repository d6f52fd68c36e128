"""The counter-based hash: a bijection with avalanche, and the uniform/normal draws from it."""

import numpy as np

from perlin_rl.noise.hashing import chain, mix64, seed_key, standard_normal_pair, unit_angle


def test_mix64_is_injective_on_consecutive_inputs_and_avalanches():
    z = np.arange(200_000, dtype=np.uint64)
    out = mix64(z)
    assert np.unique(out).size == z.size
    flipped = mix64(z ^ np.uint64(1 << 17))
    bits = np.unpackbits((out ^ flipped).view(np.uint8)).reshape(-1, 64).sum(axis=1)
    # Each output bit flips with probability 1/2: the mean of 200000 Binomial(64, 1/2) counts
    # has sd 4 / sqrt(200000) = 0.009.
    assert abs(bits.mean() - 32) < 0.05
    assert np.array_equal(z, np.arange(200_000, dtype=np.uint64))


def test_chain_depends_on_every_coordinate_and_the_seed():
    key = seed_key(3)
    a = chain(chain(key, np.array([1])), np.array([2]))
    b = chain(chain(key, np.array([2])), np.array([1]))
    c = chain(chain(seed_key(4), np.array([1])), np.array([2]))
    assert len({int(a[0]), int(b[0]), int(c[0])}) == 3
    assert seed_key(-1)[0] == seed_key(2**64 - 1)[0]


def test_angles_uniform_and_normals_standard():
    keys = mix64(np.arange(100_000, dtype=np.uint64))
    angle = unit_angle(keys)
    assert angle.min() >= 0 and angle.max() < 2 * np.pi
    # Uniform on [0, 2 pi): mean pi, sd of the mean 1.81 / sqrt(1e5) = 0.0057.
    assert abs(angle.mean() - np.pi) < 0.03
    first, second = standard_normal_pair(keys)
    both = np.concatenate([first, second])
    # sd of the mean 1 / sqrt(2e5) = 0.0022, of the std 0.0016, of their correlation 0.0032.
    assert abs(both.mean()) < 0.011
    assert abs(both.std() - 1) < 0.008
    assert abs(np.corrcoef(first, second)[0, 1]) < 0.016
    small = np.concatenate(standard_normal_pair(keys, np.float32))
    assert small.dtype == np.float32
    assert abs(small.mean()) < 0.011
    assert abs(small.std() - 1) < 0.008
