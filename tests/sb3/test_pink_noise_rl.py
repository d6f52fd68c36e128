"""Ours beside pink-noise-rl 2.0.1, the reference users come from, on what it gets wrong.

Each test measures pink-noise-rl as installed, then ours on the same question.
"""

import copy

import numpy as np
import pytest
import torch as th
from pink import PinkActionNoise, PinkNoiseDist
from pink import colorednoise as pink_colorednoise
from stable_baselines3 import TD3
from stable_baselines3.common.noise import VectorizedActionNoise

from perlin_rl.noise import make_noise
from perlin_rl.sb3 import ProcessActionNoise, make_model

from .helpers import pendulum_vec

SEQ_LEN = 50


def _draws(noise, n):
    return np.stack([np.array(noise(), copy=True) for _ in range(n)])


@pytest.mark.slow
def test_sb3_gives_every_env_the_same_pink_noise_rl_noise_where_ours_are_independent():
    theirs = TD3(
        "MlpPolicy",
        pendulum_vec([200, 200]),
        learning_starts=0,
        train_freq=8,
        seed=0,
        action_noise=PinkActionNoise(0.3, SEQ_LEN, 1, rng=np.random.default_rng(0)),
    )
    theirs.learn(8)
    # SB3 wrapped the one process in a deep copy per env: equal generators, equal noise.
    assert isinstance(theirs.action_noise, VectorizedActionNoise)
    draws = _draws(theirs.action_noise, 4 * SEQ_LEN)
    np.testing.assert_array_equal(draws[:, 0], draws[:, 1])

    ours = make_model("TD3", pendulum_vec([200, 200]), noise="pink", seed=0)
    draws = _draws(ours.action_noise, 4 * SEQ_LEN)
    # 200 steps of two independent streams: equal would be a bug, |corr| > 0.9 as well.
    assert np.abs(draws[:, 0] - draws[:, 1]).max() > 0.1
    assert abs(np.corrcoef(draws[:, 0, 0], draws[:, 1, 0])[0, 1]) < 0.9


def test_without_an_rng_the_copies_agree_for_the_first_sequence():
    noise = VectorizedActionNoise(PinkActionNoise(0.3, SEQ_LEN, 1), n_envs=2)
    draws = _draws(noise, 2 * SEQ_LEN)
    np.testing.assert_array_equal(draws[:SEQ_LEN, 0], draws[:SEQ_LEN, 1])
    assert np.abs(draws[SEQ_LEN:, 0] - draws[SEQ_LEN:, 1]).max() > 0.1


def test_pink_noise_dist_gives_every_observation_of_a_batch_the_same_eps():
    dist = PinkNoiseDist(SEQ_LEN, action_dim=1, rng=np.random.default_rng(0))
    mean, log_std = th.tensor([[0.0], [1.0], [-1.0]]), th.tensor([[0.0], [-1.0], [0.5]])
    dist.proba_distribution(mean, log_std)
    dist.sample()
    eps = (dist.gaussian_actions - mean) / log_std.exp()
    np.testing.assert_allclose(eps[0], eps[1], atol=1e-6)
    np.testing.assert_allclose(eps[0], eps[2], atol=1e-6)


def test_pink_noise_rl_ignores_episode_ends_where_ours_restart_the_env_that_ended():
    theirs = VectorizedActionNoise(
        PinkActionNoise(0.3, SEQ_LEN, 1, rng=np.random.default_rng(0)), n_envs=2
    )
    _draws(theirs, 5)
    untouched = copy.deepcopy(theirs)
    theirs.reset([0])  # what SB3 calls at env 0's episode end
    np.testing.assert_array_equal(_draws(theirs, 20), _draws(untouched, 20))

    ours = ProcessActionNoise(make_noise("pink", (2, 1), seed=0, seq_len=SEQ_LEN), sigma=0.3)
    _draws(ours, 5)
    untouched = copy.deepcopy(ours)
    ours.reset([0])
    after, continued = _draws(ours, 20), _draws(untouched, 20)
    assert np.abs(after[:, 0] - continued[:, 0]).max() > 0.1
    np.testing.assert_array_equal(after[:, 1], continued[:, 1])


@pytest.mark.parametrize(("seq_len", "theirs_at_least"), [(8, 1.25), (16, 1.15), (64, 1.08)])
def test_the_variance_of_short_pink_noise_rl_sequences_is_above_one_where_ours_is_one(
    seq_len, theirs_at_least
):
    n = 20_000
    theirs = pink_colorednoise.powerlaw_psd_gaussian(
        1, size=(n, seq_len), rng=np.random.default_rng(0)
    )
    # The variance over n sequences at each step has a standard error of about sqrt(2 / n)
    # = 0.01 relative; averaged over the steps, less. 5 standard errors: 0.05.
    assert theirs.var(axis=0).mean() > theirs_at_least
    process = make_noise("pink", (n, 1), seed=0, seq_len=seq_len)
    ours = np.stack([process.sample().copy() for _ in range(seq_len)])
    assert abs(ours.var(axis=1).mean() - 1.0) < 0.05
