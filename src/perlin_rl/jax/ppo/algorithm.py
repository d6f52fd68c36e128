"""rejax's PPO with exploration noise from `perlin_rl.jax` and SB3's PPO update.

Subclassing rejax's PPO keeps its training loop, GAE and minibatching; what changes is what
SB3 does differently: eps from our noise per env and step (restarted at episode ends), one
Adam (eps 1e-5) over actor and critic with a global gradient-norm clip, an unclipped value
loss, VecNormalize, and the bootstrap of truncated episodes from their final observation.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import optax
from flax import struct
from flax.training.train_state import TrainState
from rejax import PPO
from rejax.algos.algorithm import register_init
from rejax.algos.ppo import AdvantageMinibatch, Trajectory

from perlin_rl.jax.ppo.networks import Actor, Critic, gaussian_entropy, gaussian_log_prob
from perlin_rl.jax.ppo.normalisation import (
    init_norm,
    normalize_obs,
    normalize_reward,
    update_obs,
)
from perlin_rl.jax.registry import NoiseSwitch


class TrainStats(NamedTuple):
    """Running totals over the training episodes, and what the next step needs to go on.

    Differences between two evaluations give the numbers of the period between them.

    :ivar episode_return: (n_envs,) raw return of each env's episode so far
    :ivar last_action: (n_envs, d) the previous executed action
    :ivar last_diff: (n_envs, d) the previous action's difference from the one before it
    :ivar seen: (n_envs,) int32, the actions of each env's episode executed before this step
    :ivar episodes: the number of ended episodes
    :ivar return_sum: the sum of their returns
    :ivar successes: how many ended with `is_success`
    :ivar jerk_sum: the sum of squared jerks (mean over action dimensions) of executed actions
    :ivar jerk_count: the number of jerks summed
    """

    episode_return: jax.Array
    last_action: jax.Array
    last_diff: jax.Array
    seen: jax.Array
    episodes: jax.Array
    return_sum: jax.Array
    successes: jax.Array
    jerk_sum: jax.Array
    jerk_count: jax.Array

    @classmethod
    def start(cls, n_envs: int, n_dims: int) -> TrainStats:
        """Return the totals before the first step of `n_envs` envs with `n_dims` actions."""
        return cls(
            jnp.zeros(n_envs),
            jnp.zeros((n_envs, n_dims)),
            jnp.zeros((n_envs, n_dims)),
            jnp.zeros(n_envs, jnp.int32),
            *(jnp.zeros((), jnp.float32) for _ in range(5)),
        )


def squared_jerk(
    executed: jax.Array, last_action: jax.Array, last_diff: jax.Array, order: int
) -> tuple[jax.Array, jax.Array]:
    """Return each env's squared jerk (mean over action dimensions) and the action difference.

    The jerk is one finite difference of the actions when they are accelerations (order 1),
    two when they are velocities (order 2), as `perlin_rl.metrics.JerkMeter` takes them; it
    counts once `order` earlier actions of the same episode were executed.

    :param executed: (n, d) this step's executed actions
    :param last_action: (n, d) the previous step's
    :param last_diff: (n, d) the previous step's difference from the one before it
    :param order: 1 or 2 (`perlin_rl.metrics.jerk_order`)
    :return: the squared jerks (n,) and this step's differences (n, d)
    """
    diff = executed - last_action
    jerk = diff if order == 1 else diff - last_diff
    return jnp.mean(jerk**2, axis=-1), diff


class NoisyPPO(PPO):
    """PPO whose Gaussian policy draws eps from a `NoiseSwitch` instead of i.i.d. normals.

    :ivar noise: the noises the lanes choose from (index given to `train_lane`)
    :ivar norm_obs: normalise observations as VecNormalize
    :ivar norm_reward: normalise rewards as VecNormalize
    :ivar eval_episodes: episodes per evaluation, deterministic and noisy each
    :ivar jerk_order: finite differences of the executed actions in their jerk: 1 for forces
        and torques (accelerations), 2 for velocities (`perlin_rl.envs.actions_are`)
    :ivar eval_env: the evaluation's env, where it must not be the training env's object (a
        host env keeps one pool per call site, `perlin_rl.jax.envs.host_env`); None: `env`
    """

    noise: NoiseSwitch = struct.field(pytree_node=False, default=None)
    norm_obs: bool = struct.field(pytree_node=False, default=True)
    norm_reward: bool = struct.field(pytree_node=False, default=True)
    eval_episodes: int = struct.field(pytree_node=False, default=10)
    jerk_order: int = struct.field(pytree_node=False, default=1)
    eval_env: Any = struct.field(pytree_node=False, default=None)

    @property
    def eval_vmap_reset(self) -> Any:
        """`vmap_reset` of the evaluation's env."""
        return jax.vmap((self.eval_env or self.env).reset, in_axes=(0, None))

    @property
    def eval_vmap_step(self) -> Any:
        """`vmap_step` of the evaluation's env."""
        return jax.vmap((self.eval_env or self.env).step, in_axes=(0, 0, 0, None))

    @classmethod
    def create_agent(cls, config: dict[str, Any], env: Any, env_params: Any) -> dict[str, Any]:
        """Build SB3's separate tanh MLPs; pops `hidden`, `log_std_init`, `std` from `config`."""
        hidden = tuple(config.pop("hidden", (64, 64)))
        action_dim = int(env.action_space(env_params).shape[0])
        log_std_init = float(config.pop("log_std_init", 0.0))
        actor = Actor(action_dim, hidden, log_std_init, config.pop("std", "sb3"))
        return {"actor": actor, "critic": Critic(hidden)}

    @register_init
    def initialize_network_params(self, rng: jax.Array) -> dict[str, Any]:
        """One Adam over both networks, after clipping the global gradient norm (as SB3)."""
        rng_actor, rng_critic = jax.random.split(rng)
        obs = jnp.zeros((1, *self.env.observation_space(self.env_params).shape))
        params = {
            "actor": self.actor.init(rng_actor, obs),
            "critic": self.critic.init(rng_critic, obs),
        }
        tx = optax.chain(
            optax.clip_by_global_norm(self.max_grad_norm),
            optax.adam(self.learning_rate, eps=1e-5),
        )
        return {"agent_ts": TrainState.create(apply_fn=(), params=params, tx=tx)}

    @register_init
    def initialize_exploration_state(self, rng: jax.Array) -> dict[str, Any]:
        """Noise (branch 0 until `train_lane` sets it), VecNormalize and the episode totals."""
        obs_shape = self.env.observation_space(self.env_params).shape
        n = self.num_envs
        return {
            "noise_state": self.noise.init(rng, n, 0),
            "norm": init_norm(obs_shape, n),
            "stats": TrainStats.start(n, self.noise.n_dims),
        }

    def train_lane(self, rng: jax.Array, noise_index: jax.Array) -> tuple[Any, Any]:
        """Train one agent with noise branch `noise_index`; vmap this over seeds and noises.

        :param rng: the lane's PRNG key
        :param noise_index: int32 scalar, the branch of `noise`
        :return: the final train state and the stacked evaluations (one at step 0)
        """
        rng_init, rng_noise = jax.random.split(rng)
        ts = self.init_state(rng_init)
        # VecNormalize's reset: the first observations enter the statistics, then get scaled.
        norm = update_obs(ts.norm, ts.last_obs, self.norm_obs)
        ts = ts.replace(
            noise_state=self.noise.init(rng_noise, self.num_envs, noise_index),
            norm=norm,
            last_obs=normalize_obs(norm, ts.last_obs, self.norm_obs),
        )
        return self.train_in_order(ts)

    def train_in_order(self, ts: Any) -> tuple[Any, Any]:
        """Train from `ts` as rejax's `train` does, each evaluation ending before training goes on.

        An evaluation's result feeds nothing after it, so XLA may schedule its rollout out of
        program order: a later evaluation's reset before an earlier one's steps. A host env
        keeps its envs' state on the host, so its episodes would then start from a reset the
        policy did not see. `jax.lax.optimization_barrier` makes the train state that goes on
        wait for each evaluation, which keeps the host calls in program order.

        :param ts: the initial train state
        :return: the final train state and the stacked evaluations (one at step 0)
        """
        iterations = math.ceil(self.eval_freq / (self.num_envs * self.num_steps))

        def eval_iteration(ts: Any, _: None) -> tuple[Any, Any]:
            ts = jax.lax.fori_loop(0, iterations, lambda _, t: self.train_iteration(t), ts)
            return jax.lax.optimization_barrier((ts, self.eval_callback(self, ts, ts.rng)))

        ts, initial = jax.lax.optimization_barrier((ts, self.eval_callback(self, ts, ts.rng)))
        evaluations = math.ceil(self.total_timesteps / self.eval_freq)
        ts, evaluation = jax.lax.scan(eval_iteration, ts, None, evaluations)
        stacked = jax.tree.map(lambda i, e: jnp.concatenate([i[None], e]), initial, evaluation)
        return ts, stacked

    def policy(self, actor_params: Any, obs: jax.Array) -> tuple[jax.Array, jax.Array]:
        """Return the Gaussian policy's mean and log std at `obs` (what the loss needs).

        :param actor_params: the actor's parameters
        :param obs: normalised observations (n, obs_dim)
        :return: the mean (n, d) and the log std, (d,) or per state (n, d)
        """
        return self.actor.apply(actor_params, obs)

    def explore(
        self, actor_params: Any, obs: jax.Array, noise_state: Any, step: jax.Array
    ) -> tuple[jax.Array, jax.Array, jax.Array, Any]:
        """Return the mean, the log std, the noisy action mean + std * eps and the next state.

        :param actor_params: the actor's parameters
        :param obs: normalised observations of the envs (n_envs, obs_dim)
        :param noise_state: the state of their noise
        :param step: the step within the rollout or evaluation episode (unused by eps, whose
            state knows its own clock)
        """
        mean, log_std = self.policy(actor_params, obs)
        eps, noise_state = self.noise.sample(noise_state)
        return mean, log_std, mean + jnp.exp(log_std) * eps, noise_state

    def progress_remaining(self, ts: Any) -> jax.Array:
        """Return SB3's progress_remaining, 1 - steps so far / total_timesteps, held at 0.

        :param ts: the lane's train state
        :return: a float32 scalar (the rollouts beyond `total_timesteps`, which the rounding to
            whole evaluation periods may add, run at 0)
        """
        return jnp.maximum(0.0, 1.0 - ts.global_step / self.total_timesteps).astype(jnp.float32)

    def start_rollout(self, ts: Any) -> Any:
        """Tell the noise the progress at the rollout's start, where SB3's drop-ins tell it too.

        A k_speed schedule takes its speed for the rollout here; other noises are unchanged.

        :param ts: the lane's train state
        """
        noise_state = self.noise.set_progress(ts.noise_state, self.progress_remaining(ts))
        return ts.replace(noise_state=noise_state)

    def evaluation_noise(self, ts: Any, key: jax.Array, n_envs: int) -> Any:
        """Return the noise state of `n_envs` evaluation episodes of the lane's branch.

        A k_speed schedule explores at the training's current progress.

        :param ts: the lane's train state
        :param key: a PRNG key
        :param n_envs: the number of episodes run side by side
        """
        state = self.noise.init(key, n_envs, ts.noise_state.index)
        return self.noise.set_progress(state, self.progress_remaining(ts))

    def collect_trajectories(self, ts: Any) -> tuple[Any, Trajectory]:
        """Roll out `num_steps` steps of every env with the noisy actions of `explore`.

        The std is the actor's: one per dimension, or one per state and dimension.
        """
        space = self.env.action_space(self.env_params)

        def env_step(ts: Any, step: jax.Array) -> tuple[Any, Trajectory]:
            rng, rng_steps = jax.random.split(ts.rng)
            params = ts.agent_ts.params
            mean, log_std, action, noise_state = self.explore(
                params["actor"], ts.last_obs, ts.noise_state, step
            )
            executed = jnp.clip(action, space.low, space.high)
            keys = jax.random.split(rng_steps, self.num_envs)
            raw_obs, env_state, reward, terminated, truncated, info = self.vmap_step(
                keys, ts.env_state, executed, self.env_params
            )
            done = terminated | truncated
            norm = update_obs(ts.norm, raw_obs, self.norm_obs)
            norm, scaled = normalize_reward(norm, reward, done, self.gamma, self.norm_reward)
            final_obs = normalize_obs(norm, info["final_observation"], self.norm_obs)
            # SB3 adds gamma * V(final obs) to the reward of a step cut by the time limit; one
            # critic call values both the step's observation and the final one.
            both = self.critic.apply(params["critic"], jnp.concatenate([ts.last_obs, final_obs]))
            value, bootstrap = both[: self.num_envs], both[self.num_envs :]
            scaled = scaled + self.gamma * bootstrap * (truncated & ~terminated)
            stats = count_step(
                ts.stats, executed, reward, done, info["is_success"], self.jerk_order
            )
            transition = Trajectory(
                ts.last_obs, action, gaussian_log_prob(mean, log_std, action), scaled, value, done
            )
            ts = ts.replace(
                rng=rng,
                env_state=env_state,
                last_obs=normalize_obs(norm, raw_obs, self.norm_obs),
                last_done=done,
                global_step=ts.global_step + self.num_envs,
                noise_state=self.noise.reset(noise_state, done),
                norm=norm,
                stats=stats,
            )
            return ts, transition

        return jax.lax.scan(env_step, self.start_rollout(ts), jnp.arange(self.num_steps))

    def train_iteration(self, ts: Any) -> Any:
        """One rollout, GAE, and `num_epochs` epochs of shuffled minibatches."""
        ts, trajectories = self.collect_trajectories(ts)
        last_val = self.critic.apply(ts.agent_ts.params["critic"], ts.last_obs)
        last_val = jnp.where(ts.last_done, 0.0, last_val)
        advantages, targets = self.calculate_gae(trajectories, last_val)

        def epoch(ts: Any, _: None) -> tuple[Any, None]:
            rng, rng_shuffle = jax.random.split(ts.rng)
            batch = AdvantageMinibatch(trajectories, advantages, targets)
            minibatches = self.shuffle_and_split(batch, rng_shuffle)
            ts, _ = jax.lax.scan(
                lambda t, mb: (self.update(t, mb), None), ts.replace(rng=rng), minibatches
            )
            return ts, None

        ts, _ = jax.lax.scan(epoch, ts, None, self.num_epochs)
        return ts

    def update(self, ts: Any, batch: AdvantageMinibatch) -> Any:
        """One gradient step of SB3's PPO loss on a minibatch."""
        data = batch.trajectories

        def loss(params: Any) -> jax.Array:
            mean, log_std = self.policy(params["actor"], data.obs)
            value = self.critic.apply(params["critic"], data.obs)
            ratio = jnp.exp(gaussian_log_prob(mean, log_std, data.action) - data.log_prob)
            adv = batch.advantages
            adv = (adv - adv.mean()) / (adv.std(ddof=1) + 1e-8)
            clipped = jnp.clip(ratio, 1 - self.clip_eps, 1 + self.clip_eps)
            policy_loss = -jnp.minimum(adv * ratio, adv * clipped).mean()
            value_loss = jnp.mean((batch.targets - value) ** 2)
            # SB3's entropy loss: the mean over the minibatch (one value for a state-free std).
            entropy = jnp.mean(gaussian_entropy(log_std))
            return policy_loss - self.ent_coef * entropy + self.vf_coef * value_loss

        grads = jax.grad(loss)(ts.agent_ts.params)
        return ts.replace(agent_ts=ts.agent_ts.apply_gradients(grads=grads))


def count_step(
    stats: TrainStats,
    executed: jax.Array,
    reward: jax.Array,
    done: jax.Array,
    success: jax.Array,
    jerk_order: int,
) -> TrainStats:
    """Add one step of every env to the running totals of the training episodes.

    :param stats: the totals so far
    :param executed: (n_envs, d) the step's executed (clipped) actions
    :param reward: (n_envs,) raw rewards
    :param done: (n_envs,) whether the step ended the episode
    :param success: (n_envs,) the step's `is_success`
    :param jerk_order: 1 or 2, see `squared_jerk`
    :return: the new totals
    """
    episode_return = stats.episode_return + reward
    jerk, diff = squared_jerk(executed, stats.last_action, stats.last_diff, jerk_order)
    counted = stats.seen >= jerk_order
    return TrainStats(
        episode_return=jnp.where(done, 0.0, episode_return),
        last_action=executed,
        last_diff=diff,
        seen=jnp.where(done, 0, stats.seen + 1),
        episodes=stats.episodes + done.sum(),
        return_sum=stats.return_sum + jnp.where(done, episode_return, 0.0).sum(),
        successes=stats.successes + (done & success).sum(),
        jerk_sum=stats.jerk_sum + jnp.where(counted, jerk, 0.0).sum(),
        jerk_count=stats.jerk_count + counted.sum(),
    )
