"""Colored noise: unit variance, correlation rising with beta, sequences renewed on reset."""

import itertools
import re

import numpy as np
import pytest

from perlin_rl.noise import make_noise
from perlin_rl.noise.colored import MAX_SEQ_LEN, colorednoise_variance

from .helpers import lag1, run


@pytest.mark.parametrize(
    ("kind", "params"),
    [
        ("pink", {}),
        ("halfbeta", {}),
        ("colored", {"beta": 2.0}),
        ("colored", {"beta": 0.0}),
    ],
)
def test_pooled_mean_zero_second_moment_one(kind, params):
    # 128 sequences of 1000 steps. Over 2000 sequences of the worst case (beta 2) a
    # sequence's mean had sd 0.49 and its mean square sd 0.6, so the pooled values have sd
    # <= 0.49 / sqrt(128) = 0.043 and 0.053: bounds 0.22 and 0.27 are 5 sd.
    x = run(make_noise(kind, (64, 2), seed=0, **params), 1000).astype(np.float64)
    assert abs(x.mean()) < 0.22
    assert abs(np.mean(x**2) - 1) < 0.27


def test_correlation_rises_with_beta():
    rho = [
        lag1(run(make_noise("colored", (16, 2), seed=1, beta=b), 500)) for b in (0.0, 0.5, 1.0, 2.0)
    ]
    assert all(a < b for a, b in itertools.pairwise(rho))
    assert abs(rho[0]) < 0.03
    assert rho[-1] > 0.9


def test_expected_mean_square_is_one():
    # 4000 pink sequences: the mean square of a sequence has sd 0.2, so the pooled mean
    # square has sd 0.2 / sqrt(4000) = 0.0032 (uncorrected it would be 1.074).
    x = run(make_noise("pink", (2000, 2), seed=3, seq_len=200), 200).astype(np.float64)
    assert abs(np.mean(x**2) - 1) < 0.016
    assert colorednoise_variance(1.0, 1000) == pytest.approx(1.0737, abs=1e-4)
    assert colorednoise_variance(0.0, 2) == pytest.approx(4.0)


def test_pink_and_halfbeta_are_colored_with_fixed_beta():
    for kind, beta in (("pink", 1.0), ("halfbeta", 0.5)):
        fixed = run(make_noise(kind, (2, 3), seed=4, seq_len=50), 120)
        general = run(make_noise("colored", (2, 3), seed=4, beta=beta, seq_len=50), 120)
        assert np.array_equal(fixed, general)


def test_new_sequence_after_seq_len_steps_and_on_reset():
    proc = make_noise("pink", (3, 2), seed=2, seq_len=8)
    x = run(proc, 24)
    assert not np.any(x[:8] == x[8:16])
    proc.reset([1])
    assert np.array_equal(proc.state_dict()["steps"], [8, 0, 8])
    before = proc.state_dict()["sequences"]
    y = run(proc, 3)
    after = proc.state_dict()["sequences"]
    # Env 1 plays the sequence drawn at its reset; envs 0 and 2 renewed theirs at step 8.
    assert np.array_equal(y[:, 1], before[:3, 1])
    assert np.array_equal(y[:, [0, 2]], after[:3][:, [0, 2]])
    assert np.array_equal(proc.state_dict()["steps"], [3, 3, 3])


def test_bad_parameters():
    for bad in (-0.5, np.inf, "pink", None):
        with pytest.raises(ValueError, match="beta must be a finite number >= 0"):
            make_noise("colored", 3, beta=bad)
    for kind in ("pink", "halfbeta", "colored"):
        with pytest.raises(ValueError, match="seq_len must be an integer >= 2"):
            make_noise(kind, 3, seq_len=1)


@pytest.mark.parametrize("kind", ["pink", "halfbeta"])
def test_colorednoise_variance_is_the_packages_own(kind):
    # 128 sequences of 2048 steps at the package's scale: E[x^2] = colorednoise_variance
    # (1.07 for pink); the pooled mean square has sd <= 0.053 as above, bound 5 sd.
    beta = {"pink": 1.0, "halfbeta": 0.5}[kind]
    proc = make_noise(kind, (64, 2), seed=4, seq_len=2048, variance="colorednoise")
    x = run(proc, 2048).astype(np.float64)
    assert abs(np.mean(x**2) - colorednoise_variance(beta, 2048)) < 0.27
    unit = make_noise(kind, (64, 2), seed=4, seq_len=2048)
    ratio = np.sqrt(colorednoise_variance(beta, 2048))
    np.testing.assert_allclose(run(unit, 5) * ratio, x[:5], rtol=1e-5)


def test_restart_never_draws_once_and_cycles():
    proc = make_noise("pink", (3, 2), seed=5, seq_len=16, restart="never")
    first = run(proc, 16)
    proc.reset()
    proc.reset([0])
    np.testing.assert_array_equal(run(proc, 32), np.concatenate([first, first]))
    assert proc.params == {"seq_len": 16, "restart": "never"}
    clone = make_noise("pink", (3, 2), seed=0, **proc.params)
    clone.load_state_dict(proc.state_dict())
    np.testing.assert_array_equal(run(clone, 20), run(proc, 20))
    # The default redraws at the end of a sequence and at a reset.
    episodic = make_noise("pink", (3, 2), seed=5, seq_len=16)
    np.testing.assert_array_equal(run(episodic, 16), first)
    assert not np.allclose(run(episodic, 16), first)


def test_unknown_variance_names_the_choices():
    with pytest.raises(
        ValueError, match="unknown variance 'one'; choose one of: unit, colorednoise"
    ):
        make_noise("colored", 2, variance="one")


@pytest.mark.parametrize(
    ("shape", "seq_len", "message"),
    [
        ((2, 2), 10**9, "seq_len must be at most 1,048,576 (2^20, longer than any episode"),
        ((2, 2), 2**20 + 1, "got 1,048,577"),
        ((512, 512), 1000, "262,144 envs and dimensions is 262,144,000 values held in memory"),
    ],
)
def test_seq_len_is_bounded_by_the_memory_it_holds(shape, seq_len, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        make_noise("pink", shape=shape, seed=0, seq_len=seq_len)


def test_the_longest_seq_len_still_builds():
    proc = make_noise("pink", shape=(1, 1), seed=0, seq_len=MAX_SEQ_LEN)
    assert proc.params["seq_len"] == MAX_SEQ_LEN
