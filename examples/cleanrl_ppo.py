"""PPO in one file, CleanRL style, exploring with Perlin noise from the framework-free core.

No Stable-Baselines3: a Gaussian policy samples `mean + std * eps`, and `eps` comes from
`perlin_rl.noise` instead of `torch.randn`, one stream per env, restarted at its episode end.
Everything else (the log-likelihood, the PPO ratio, the entropy) is the Gaussian's.
Run: python examples/cleanrl_ppo.py [--total-timesteps 100000] [--noise perlin]
"""

from __future__ import annotations

import argparse
import dataclasses
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import torch
from torch import nn
from torch.distributions import Normal

from perlin_rl.noise import make_noise


@dataclass
class Args:
    """The hyper-parameters, all in one place (each is also a command-line option)."""

    env_id: str = "Pendulum-v1"
    noise: str = "perlin"
    k_speed: float = 0.33  # Perlin's step along its line: smaller is smoother
    seed: int = 0
    total_timesteps: int = 100_000
    num_envs: int = 4
    num_steps: int = 256  # steps per env per rollout
    learning_rate: float = 3e-4
    gamma: float = 0.9
    gae_lambda: float = 0.95
    update_epochs: int = 10
    num_minibatches: int = 16
    clip_coef: float = 0.2
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5


def parse_args() -> Args:
    """Return the Args, each field overridable as --field-name."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for field in dataclasses.fields(Args):
        flag = "--" + field.name.replace("_", "-")
        parser.add_argument(flag, type=type(field.default), default=field.default)
    return Args(**vars(parser.parse_args()))


def layer(n_in: int, n_out: int, std: float = np.sqrt(2)) -> nn.Linear:
    """Return an orthogonally initialised linear layer."""
    linear = nn.Linear(n_in, n_out)
    nn.init.orthogonal_(linear.weight, std)
    nn.init.constant_(linear.bias, 0.0)
    return linear


class Agent(nn.Module):
    """A tanh MLP critic and a Gaussian actor with a state-independent log std."""

    def __init__(self, obs_dim: int, act_dim: int) -> None:
        super().__init__()
        self.critic = nn.Sequential(
            layer(obs_dim, 64), nn.Tanh(), layer(64, 64), nn.Tanh(), layer(64, 1, std=1.0)
        )
        self.actor_mean = nn.Sequential(
            layer(obs_dim, 64), nn.Tanh(), layer(64, 64), nn.Tanh(), layer(64, act_dim, std=0.01)
        )
        self.actor_logstd = nn.Parameter(torch.zeros(1, act_dim))

    def value(self, obs: torch.Tensor) -> torch.Tensor:
        """Return V(obs)."""
        return self.critic(obs).squeeze(-1)

    def dist(self, obs: torch.Tensor) -> Normal:
        """Return the policy's Gaussian at obs."""
        mean = self.actor_mean(obs)
        return Normal(mean, self.actor_logstd.expand_as(mean).exp())


def main() -> None:
    """Train PPO and print the mean return of the last episodes."""
    args = parse_args()
    torch.manual_seed(args.seed)
    envs = gym.vector.SyncVectorEnv(
        [lambda: gym.wrappers.ClipAction(gym.make(args.env_id)) for _ in range(args.num_envs)],
        autoreset_mode=gym.vector.AutoresetMode.SAME_STEP,
    )
    envs = gym.wrappers.vector.RecordEpisodeStatistics(envs)
    obs_dim = envs.single_observation_space.shape[0]
    act_dim = envs.single_action_space.shape[0]
    agent = Agent(obs_dim, act_dim)
    optimizer = torch.optim.Adam(agent.parameters(), lr=args.learning_rate, eps=1e-5)

    # The one line that differs from CleanRL: eps from a noise process, one row per env.
    params = {"k_speed": args.k_speed} if args.noise == "perlin" else {}
    noise = make_noise(args.noise, (args.num_envs, act_dim), seed=args.seed, **params)

    batch_size = args.num_envs * args.num_steps
    minibatch_size = batch_size // args.num_minibatches
    shape = (args.num_steps, args.num_envs)
    obs_buf = torch.zeros((*shape, obs_dim))
    act_buf = torch.zeros((*shape, act_dim))
    logp_buf, rew_buf, done_buf, val_buf = (torch.zeros(shape) for _ in range(4))

    obs, _ = envs.reset(seed=args.seed)
    next_obs = torch.as_tensor(obs, dtype=torch.float32)
    next_done = torch.zeros(args.num_envs)
    returns: list[float] = []
    for _ in range(max(1, args.total_timesteps // batch_size)):
        for step in range(args.num_steps):
            obs_buf[step], done_buf[step] = next_obs, next_done
            with torch.no_grad():
                dist = agent.dist(next_obs)
                eps = torch.as_tensor(noise.sample())
                action = dist.mean + dist.stddev * eps  # instead of dist.sample()
                logp_buf[step] = dist.log_prob(action).sum(-1)
                val_buf[step] = agent.value(next_obs)
            act_buf[step] = action
            obs, reward, terminated, truncated, info = envs.step(action.numpy())
            done = np.logical_or(terminated, truncated)
            if done.any():
                noise.reset(np.flatnonzero(done))  # new episodes get fresh noise
                returns.extend(info["episode"]["r"][info["_episode"]].tolist())
            rew_buf[step] = torch.as_tensor(reward, dtype=torch.float32)
            next_obs = torch.as_tensor(obs, dtype=torch.float32)
            next_done = torch.as_tensor(done, dtype=torch.float32)

        # Generalised advantage estimation (a time limit is treated as an end, as CleanRL does).
        with torch.no_grad():
            next_value = agent.value(next_obs)
            advantages = torch.zeros(shape)
            last = torch.zeros(args.num_envs)
            for t in reversed(range(args.num_steps)):
                not_done = 1.0 - (next_done if t == args.num_steps - 1 else done_buf[t + 1])
                value_next = next_value if t == args.num_steps - 1 else val_buf[t + 1]
                delta = rew_buf[t] + args.gamma * value_next * not_done - val_buf[t]
                last = delta + args.gamma * args.gae_lambda * not_done * last
                advantages[t] = last
            targets = advantages + val_buf

        b_obs, b_act = obs_buf.reshape(-1, obs_dim), act_buf.reshape(-1, act_dim)
        b_logp, b_adv = logp_buf.reshape(-1), advantages.reshape(-1)
        b_targets = targets.reshape(-1)
        for _ in range(args.update_epochs):
            for idx in torch.randperm(batch_size).split(minibatch_size):
                dist = agent.dist(b_obs[idx])
                ratio = (dist.log_prob(b_act[idx]).sum(-1) - b_logp[idx]).exp()
                adv = b_adv[idx]
                adv = (adv - adv.mean()) / (adv.std() + 1e-8)
                clipped = ratio.clamp(1 - args.clip_coef, 1 + args.clip_coef)
                pg_loss = -torch.min(ratio * adv, clipped * adv).mean()
                v_loss = 0.5 * (agent.value(b_obs[idx]) - b_targets[idx]).pow(2).mean()
                entropy = dist.entropy().sum(-1).mean()
                loss = pg_loss + args.vf_coef * v_loss - args.ent_coef * entropy
                optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), args.max_grad_norm)
                optimizer.step()
        if returns:
            print(
                f"episodes {len(returns)}: mean return of the last 10 {np.mean(returns[-10:]):.1f}"
            )
    envs.close()


if __name__ == "__main__":
    main()
