import math
from collections.abc import Callable
from functools import cache

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import torch as th
from stable_baselines3.common.distributions import StateDependentNoiseDistribution

from perlin_rl.jax.envs import make_jax_env
from perlin_rl.jax.ppo.gsde import GSDEPPO, GSDEActor, GSDEMatrices, gsde_log_std, gsde_noise
from perlin_rl.jax.ppo.networks import Actor, gaussian_entropy, gaussian_log_prob
from perlin_rl.jax.ppo.trainer import ppo_settings, train_many

ENV = "MountainCarContinuous-v0"


def _sb3_distribution(latent_dim: int, action_dim: int) -> StateDependentNoiseDistribution:
    # SB3's PPO with use_sde=True: ActorCriticPolicy's defaults for the distribution.
    dist = StateDependentNoiseDistribution(action_dim, full_std=True, use_expln=False)
    dist.proba_distribution_net(latent_dim, log_std_init=0.0)
    return dist


def test_log_prob_entropy_and_noise_are_sb3s() -> None:
    rng = np.random.default_rng(3)
    n, k, d = 9, 5, 2
    latent = np.tanh(rng.normal(size=(n, k))).astype(np.float32)
    mean = rng.normal(size=(n, d)).astype(np.float32)
    log_std = rng.normal(scale=0.7, size=(k, d)).astype(np.float32)
    action = (mean + rng.normal(size=(n, d))).astype(np.float32)
    matrices = rng.normal(size=(n, k, d)).astype(np.float32)
    dist = _sb3_distribution(k, d)
    dist.proba_distribution(th.from_numpy(mean), th.from_numpy(log_std), th.from_numpy(latent))
    ours = gsde_log_std(jnp.asarray(latent), jnp.asarray(log_std))
    log_prob = gaussian_log_prob(jnp.asarray(mean), ours, jnp.asarray(action))
    want = dist.log_prob(th.from_numpy(action)).numpy()
    np.testing.assert_allclose(np.asarray(log_prob), want, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(
        np.asarray(gaussian_entropy(ours)), dist.entropy().numpy(), rtol=1e-5, atol=1e-6
    )
    np.testing.assert_allclose(
        np.exp(np.asarray(ours)), dist.distribution.stddev.numpy(), rtol=1e-6
    )
    # A latent of zeros leaves the epsilon: std sqrt(1e-6), not 0.
    zero = gsde_log_std(jnp.zeros((1, k)), jnp.asarray(log_std))
    np.testing.assert_allclose(np.asarray(zero), 0.5 * math.log(1e-6), rtol=1e-6)
    # One matrix per env: SB3's batched get_noise when the batch is the envs.
    dist.exploration_matrices = th.from_numpy(matrices)
    want_noise = dist.get_noise(th.from_numpy(latent)).numpy()
    got_noise = gsde_noise(jnp.asarray(latent), jnp.asarray(matrices))
    np.testing.assert_allclose(np.asarray(got_noise), want_noise, rtol=1e-5, atol=1e-6)


def test_the_actor_starts_as_sb3s_gsde_policy_and_as_the_noisy_actor() -> None:
    obs = jax.random.normal(jax.random.key(2), (6, 2))
    key = jax.random.key(4)
    params = GSDEActor(1).init(key, obs)
    log_std = params["params"]["log_std"]
    # SB3: a (latent_dim, action_dim) parameter filled with log_std_init (table 1: log 1 = 0).
    assert log_std.shape == (64, 1) and np.all(np.asarray(log_std) == 0.0)
    mean, per_state, latent = GSDEActor(1).apply(params, obs)
    # One key gives the gSDE actor the mean network of the other arms' actor.
    same_mean, _ = Actor(1).apply(Actor(1).init(key, obs), obs)
    np.testing.assert_array_equal(np.asarray(mean), np.asarray(same_mean))
    variance = np.sum(np.asarray(latent, np.float64) ** 2, axis=-1, keepdims=True)
    np.testing.assert_allclose(np.exp(2 * np.asarray(per_state)), variance + 1e-6, rtol=1e-5)


def test_no_gradient_reaches_the_latent_through_the_std() -> None:
    obs = jax.random.normal(jax.random.key(5), (8, 2))
    actor = GSDEActor(2)
    params = actor.init(jax.random.key(6), obs)

    def std_sum(p: dict) -> jax.Array:
        return actor.apply(p, obs)[1].sum()

    grads = jax.grad(std_sum)(params)["params"]
    # learn_features=False: only the log_std parameter moves the std.
    assert np.abs(np.asarray(grads["log_std"])).sum() > 0
    hidden = [grads[name] for name in grads if name != "log_std"]
    assert all(np.all(np.asarray(g) == 0) for layer in hidden for g in jax.tree.leaves(layer))
    # The mean's gradient does reach the hidden layers.
    mean_grads = jax.grad(lambda p: actor.apply(p, obs)[0].sum())(params)["params"]
    assert np.abs(np.asarray(mean_grads["Dense_1"]["kernel"])).sum() > 0


SAMPLE_FREQS = (4, 3, -1)


@cache
def _collect() -> tuple[GSDEPPO, Callable]:
    # One program for every frequency: a lane's sample_freq is a traced value of its state.
    env, env_params = make_jax_env(ENV)
    algo = GSDEPPO.create(
        env=env,
        env_params=env_params.replace(max_steps_in_episode=6),
        noise=GSDEMatrices(SAMPLE_FREQS, 1, 1),
        hidden=(1,),
        num_envs=3,
        num_steps=10,
        num_minibatches=1,
        norm_obs=False,
        norm_reward=False,
    )
    return algo, jax.jit(algo.collect_trajectories)


def _rollout_matrices(sample_freq: int) -> tuple[np.ndarray, np.ndarray]:
    # A one-unit latent and one action dimension: noise = latent * m, so m of every step and
    # env is noise / latent, read from two rollouts of `collect_trajectories`.
    algo, collect = _collect()
    ts = algo.init_state(jax.random.key(0))
    ts = ts.replace(
        noise_state=algo.noise.init(jax.random.key(1), 3, SAMPLE_FREQS.index(sample_freq))
    )
    matrices, dones = [], []
    for _ in range(2):
        ts, trajectory = collect(ts)
        mean, _, latent = algo.actor.apply(ts.agent_ts.params["actor"], trajectory.obs)
        matrices.append(np.asarray((trajectory.action - mean) / latent)[..., 0])
        dones.append(np.asarray(trajectory.done))
    return np.concatenate(matrices), np.concatenate(dones)


@pytest.mark.parametrize(("sample_freq", "blocks"), [(4, [0, 4, 8]), (3, [0, 3, 6, 9]), (-1, [0])])
def test_matrices_are_redrawn_at_the_rollouts_start_and_every_sample_freq_steps(
    sample_freq: int, blocks: list[int]
) -> None:
    matrices, dones = _rollout_matrices(sample_freq)
    # Episodes of 6 steps end inside the rollouts of 10: no redraw there.
    assert dones[5].all() and dones[:10].sum() == 3
    starts = [t + offset for offset in (0, 10) for t in blocks]
    for start, end in zip(starts, [*starts[1:], 20], strict=True):
        # Every env's matrix is held from one draw to the next ...
        held = matrices[start : start + 1].repeat(end - start, axis=0)
        np.testing.assert_allclose(matrices[start:end], held, rtol=1e-4, atol=1e-5)
        # ... and every env's changes at each draw.
        if start > 0:
            assert np.all(np.abs(matrices[start] - matrices[start - 1]) > 1e-3), start
    # Each env has its own matrix.
    assert np.all(np.abs(np.diff(matrices, axis=1)) > 1e-3)


def test_settings_are_table_1s_gsde_column() -> None:
    total, per_env = (
        ppo_settings("base", "total", noise="gsde"),
        ppo_settings("base", "per_env", noise="gsde"),
    )
    assert total["num_epochs"] == 20 and total["num_minibatches"] == 1
    assert per_env["num_epochs"] == 20 and per_env["num_minibatches"] == 4
    assert total["learning_rate"] == ppo_settings("base", "total")["learning_rate"]


def test_gsde_beside_other_noises_is_refused_in_one_call() -> None:
    with pytest.raises(
        ValueError, match=r"program of its own.*choose one of: \['gsde'\], \['perlin'\]"
    ):
        train_many(ENV, ["perlin", "gsde"], [0], timesteps=2048)
    with pytest.raises(
        ValueError, match="std 'softplus' is the noisy policy's; gsde has SB3's own"
    ):
        train_many(ENV, ["gsde"], [0], timesteps=2048, std="softplus")
    with pytest.raises(ValueError, match=r"sde_sample_freq of 'gsde' must be an int, got 1\.5"):
        train_many(ENV, ["gsde"], [0], timesteps=2048, noise_params=[{"sde_sample_freq": 1.5}])


@pytest.mark.slow
def test_two_vmapped_gsde_seeds_are_finite_and_reproducible() -> None:
    # Seeds 0 and 1 in one call, then seed 1 again in a second call of the same program (two
    # lanes a call, the second padded with a copy): at lane 0, not 1, beside itself, not seed 0.
    kwargs = {"timesteps": 2048, "eval_every": 2048, "eval_episodes": 1}
    runs = train_many(ENV, ["gsde"], [0, 1, 1], max_lanes=2, **kwargs)
    assert runs.settings["num_epochs"] == 20 and runs.timesteps == 2048
    for field in runs.evaluations:
        assert np.all(np.isfinite(np.asarray(field)))
        np.testing.assert_allclose(np.asarray(field)[0, 2], np.asarray(field)[0, 1], rtol=1e-4)
