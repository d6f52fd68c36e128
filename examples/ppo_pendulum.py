"""PPO with Perlin noise on Pendulum, two ways: `make_model`, and the plain SB3 constructor.

Run: python examples/ppo_pendulum.py [--timesteps 100000]
"""

from __future__ import annotations

import argparse

# perlin_rl.sb3 first: it imports the old gym (pybullet's) quietly; SB3 would print its banner.
from perlin_rl.sb3 import NoisyActorCriticPolicy, make_model

# isort: split
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

from perlin_rl.sb3 import attach_noise_resets


def main() -> None:
    """Train both models and print their mean evaluation returns."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=int, default=100_000)
    args = parser.parse_args()
    ppo_kwargs = {"n_steps": 256, "batch_size": 64, "gae_lambda": 0.95, "gamma": 0.9}

    # 1. make_model picks the noisy policy for PPO; each of the 4 envs gets its own stream.
    env = make_vec_env("Pendulum-v1", n_envs=4, seed=0)
    model = make_model(
        "PPO", env, noise="perlin", noise_kwargs={"k_speed": 0.33}, seed=0, **ppo_kwargs
    )
    model.learn(args.timesteps)  # each env's noise restarts at its episode end
    mean, std = evaluate_policy(model, env, n_eval_episodes=4)
    print(f"make_model: return {mean:.1f} +- {std:.1f}")

    # 2. The same policy the plain SB3 way: the noise goes in policy_kwargs, and one call
    # makes each env's noise restart at its episode end (make_model makes it itself).
    env = make_vec_env("Pendulum-v1", n_envs=4, seed=0)
    model = PPO(
        NoisyActorCriticPolicy,
        env,
        seed=0,
        policy_kwargs={"noise": "perlin", "noise_kwargs": {"k_speed": 0.33}},
        **ppo_kwargs,
    )
    attach_noise_resets(model)
    model.learn(args.timesteps)
    mean, std = evaluate_policy(model, env, n_eval_episodes=4)
    print(f"plain SB3:  return {mean:.1f} +- {std:.1f}")


if __name__ == "__main__":
    main()
