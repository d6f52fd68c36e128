"""Each sbx algorithm learns Pendulum-v1 with Perlin noise (CPU seconds measured on 2 cores)."""

import pytest
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

from perlin_rl.sbx import make_model

# Budgets measured on this 2-core machine (seed 0): PPO 64k steps (16 rollouts of 4 x 1024) in
# minibatches of 256, 20 epochs at lr 3e-3, 18 s of CPU (return -211; the former batch 64, 10
# epochs at lr 1e-3 took 100k steps, 46 s, for -248), SAC 8k 17 s (-163), TD3 5k 9 s (-164); a
# random policy scores about -1200.
CASES = {
    "PPO": (
        65_536,
        {
            "n_steps": 1024,
            "batch_size": 256,
            "gae_lambda": 0.95,
            "gamma": 0.9,
            "n_epochs": 20,
            "ent_coef": 0.0,
            "learning_rate": 3e-3,
            "clip_range": 0.2,
            "policy_kwargs": {"log_std_init": -1.0},
        },
    ),
    "SAC": (8_000, {}),
    "TD3": (5_000, {}),
}
OFF_POLICY = {
    "learning_starts": 500,
    "learning_rate": 1e-3,
    "train_freq": 8,
    "gradient_steps": 8,
    "policy_kwargs": {"net_arch": [64, 64]},
}


@pytest.mark.slow
@pytest.mark.parametrize("algo", list(CASES))
def test_learns_pendulum_with_perlin_noise(algo):
    steps, kwargs = CASES[algo]
    env = make_vec_env("Pendulum-v1", n_envs=4, seed=0) if algo == "PPO" else "Pendulum-v1"
    model = make_model(algo, env, noise="perlin", seed=0, **(kwargs or OFF_POLICY))
    model.learn(steps)
    eval_env = make_vec_env("Pendulum-v1", n_envs=1, seed=1)
    mean, _ = evaluate_policy(model, eval_env, n_eval_episodes=5, deterministic=True)
    assert mean > -400
