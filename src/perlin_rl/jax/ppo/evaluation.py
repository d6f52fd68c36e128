"""The evaluation of a NoisyPPO lane: deterministic and noisy episodes, and training totals.

Runs inside the compiled program at every `eval_freq` steps, as the harness's
EvaluationCallback does for SB3 (the training statistics of VecNormalize, raw rewards).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import jax
import jax.numpy as jnp

from perlin_rl.jax.ppo.algorithm import NoisyPPO, squared_jerk
from perlin_rl.jax.ppo.normalisation import normalize_obs


class Evaluation(NamedTuple):
    """One evaluation of a lane (scalars; stacked over evaluations and lanes by the trainer).

    :ivar timestep: environment steps of training so far
    :ivar return_mean: mean return of the deterministic policy
    :ivar return_std: std of those returns
    :ivar stochastic_return_mean: mean return of the noisy policy
    :ivar success_rate: fraction of deterministic episodes with `is_success`
    :ivar msj: mean squared jerk of the noisy policy's executed actions
    :ivar train_episodes: training episodes ended so far (a running total)
    :ivar train_return_sum: the sum of their returns
    :ivar train_successes: how many of them succeeded
    :ivar train_jerk_sum: the sum of squared jerks of the executed training actions
    :ivar train_jerk_count: the number of those jerks
    """

    timestep: jax.Array
    return_mean: jax.Array
    return_std: jax.Array
    stochastic_return_mean: jax.Array
    success_rate: jax.Array
    msj: jax.Array
    train_episodes: jax.Array
    train_return_sum: jax.Array
    train_successes: jax.Array
    train_jerk_sum: jax.Array
    train_jerk_count: jax.Array


class _Rollout(NamedTuple):
    obs: jax.Array
    env_state: Any
    noise_state: Any
    active: jax.Array
    returns: jax.Array
    success: jax.Array
    last_action: jax.Array
    last_diff: jax.Array
    jerk_sum: jax.Array
    jerk_count: jax.Array


def _episodes(algo: NoisyPPO, ts: Any, rng: jax.Array) -> _Rollout:
    # `eval_episodes` deterministic then as many noisy episodes side by side, to the time
    # limit, ended ones masked out: one rollout (and one compiled copy of the step) for both.
    n = 2 * algo.eval_episodes
    noisy = jnp.arange(n) >= algo.eval_episodes
    rng_reset, rng_noise, rng_steps = jax.random.split(rng, 3)
    obs, env_state = algo.eval_vmap_reset(jax.random.split(rng_reset, n), algo.env_params)
    space = algo.env.action_space(algo.env_params)
    zeros = jnp.zeros(n)
    start = _Rollout(
        obs,
        env_state,
        algo.evaluation_noise(ts, rng_noise, n),
        jnp.ones(n, bool),
        zeros,
        zeros,
        jnp.zeros((n, algo.noise.n_dims)),
        jnp.zeros((n, algo.noise.n_dims)),
        zeros,
        zeros,
    )

    def step(r: _Rollout, xs: tuple[jax.Array, jax.Array]) -> tuple[_Rollout, None]:
        key, t = xs
        obs = normalize_obs(ts.norm, r.obs, algo.norm_obs)
        mean, _, explored, noise_state = algo.explore(
            ts.agent_ts.params["actor"], obs, r.noise_state, t
        )
        action = jnp.where(noisy[:, None], explored, mean)
        executed = jnp.clip(action, space.low, space.high)
        next_obs, env_state, reward, terminated, truncated, info = algo.eval_vmap_step(
            jax.random.split(key, n), r.env_state, executed, algo.env_params
        )
        done = terminated | truncated
        has_jerk = r.active & (t >= algo.jerk_order)
        jerk, diff = squared_jerk(executed, r.last_action, r.last_diff, algo.jerk_order)
        return _Rollout(
            next_obs,
            env_state,
            noise_state,
            r.active & ~done,
            r.returns + jnp.where(r.active, reward, 0.0),
            jnp.where(r.active & done & info["is_success"], 1.0, r.success),
            executed,
            diff,
            r.jerk_sum + jnp.where(has_jerk, jerk, 0.0),
            r.jerk_count + has_jerk,
        ), None

    steps = algo.env_params.max_steps_in_episode
    end, _ = jax.lax.scan(step, start, (jax.random.split(rng_steps, steps), jnp.arange(steps)))
    return end


def evaluate(algo: NoisyPPO, ts: Any, rng: jax.Array) -> Evaluation:
    """Evaluate a lane: rejax's `eval_callback` signature (algo, train state, key).

    :param algo: the algorithm
    :param ts: the lane's train state
    :param rng: a PRNG key
    :return: the evaluation
    """
    end = _episodes(algo, ts, jax.random.fold_in(rng, 1))
    n = algo.eval_episodes
    returns, noisy_returns = end.returns[:n], end.returns[n:]
    stats = ts.stats
    return Evaluation(
        timestep=jnp.asarray(ts.global_step, jnp.float32),
        return_mean=returns.mean(),
        return_std=returns.std(),
        stochastic_return_mean=noisy_returns.mean(),
        success_rate=end.success[:n].mean(),
        msj=jnp.mean(end.jerk_sum[n:] / jnp.maximum(end.jerk_count[n:], 1.0)),
        train_episodes=stats.episodes,
        train_return_sum=stats.return_sum,
        train_successes=stats.successes,
        train_jerk_sum=stats.jerk_sum,
        train_jerk_count=stats.jerk_count,
    )
