"""SAC and TD3 with Perlin noise on Pendulum.

SAC keeps its squashed Gaussian and draws its eps from the noise; TD3 adds `sigma * eps` to its
deterministic action. Run: python examples/sac_td3_pendulum.py [--timesteps 20000]
"""

from __future__ import annotations

import argparse

# perlin_rl.sb3 first: it imports the old gym (pybullet's) quietly; SB3 would print its banner.
from perlin_rl.sb3 import make_model

# isort: split
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy


def main() -> None:
    """Train SAC and TD3 and print their mean evaluation returns."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=int, default=20_000)
    args = parser.parse_args()
    learning_starts = min(1_000, args.timesteps // 2)

    env = make_vec_env("Pendulum-v1", n_envs=1, seed=0)
    sac = make_model(
        "SAC",
        env,
        noise="perlin",
        noise_kwargs={"k_speed": 0.33},
        seed=0,
        learning_starts=learning_starts,
    )
    sac.learn(args.timesteps)
    mean, std = evaluate_policy(sac, env, n_eval_episodes=4)
    print(f"SAC: return {mean:.1f} +- {std:.1f}")

    # sigma is TD3's exploration std in the scaled action space [-1, 1].
    td3 = make_model(
        "TD3",
        env,
        noise="perlin",
        noise_kwargs={"k_speed": 0.33, "sigma": 0.1},
        seed=0,
        learning_starts=learning_starts,
    )
    td3.learn(args.timesteps)
    mean, std = evaluate_policy(td3, env, n_eval_episodes=4)
    print(f"TD3: return {mean:.1f} +- {std:.1f}")


if __name__ == "__main__":
    main()
