"""sbx's SAC with Perlin noise on Pendulum.

The jitted SAC of sbx (Stable-Baselines in JAX), its squashed Gaussian drawing eps from Perlin
noise; saved and loaded with the noise's state. Run: python examples/sbx_sac_pendulum.py
[--timesteps 8000]
"""

from __future__ import annotations

import argparse

from sbx import SAC
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

from perlin_rl.sbx import attach_noise_resets, make_model


def main() -> None:
    """Train SAC, save and reload it, and print its mean evaluation return."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=int, default=8_000)
    args = parser.parse_args()

    env = make_vec_env("Pendulum-v1", n_envs=1, seed=0)
    model = make_model(
        "SAC",
        env,
        noise="perlin",
        noise_kwargs={"k_speed": 0.33},
        seed=0,
        learning_starts=min(500, args.timesteps // 2),
        train_freq=8,
        gradient_steps=8,
        policy_kwargs={"net_arch": [64, 64]},
    )
    model.learn(args.timesteps)
    model.save("sbx_sac_perlin")

    # The noise's kind, parameters and stream state come back with the model; a loaded model's
    # env needs the episode-end restarts attached again.
    model = SAC.load("sbx_sac_perlin", env=env)
    attach_noise_resets(model)
    print(f"noise: {model.policy.noise_streams!r}")
    eval_env = make_vec_env("Pendulum-v1", n_envs=1, seed=1)
    mean, std = evaluate_policy(model, eval_env, n_eval_episodes=4, deterministic=True)
    print(f"SAC (sbx): return {mean:.1f} +- {std:.1f}")


if __name__ == "__main__":
    main()
