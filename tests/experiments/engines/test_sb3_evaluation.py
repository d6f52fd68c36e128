from stable_baselines3 import PPO

from perlin_rl.envs import make_env
from perlin_rl.experiments.engines.sb3_evaluation import run_episodes


def test_episodes_are_spread_over_the_envs_and_counted_once():
    env = make_env("Pendulum-v1", n_envs=2, seed=0, normalize=False)
    model = PPO("MlpPolicy", env, n_steps=64, seed=0)
    returns, successes, msj = run_episodes(model, env, 3, True, "acceleration")
    assert len(returns) == 3 and successes == []
    assert all(-2000.0 < r <= 0.0 for r in returns)  # Pendulum's 200 steps of reward in [-16.3, 0]
    assert msj is not None and msj >= 0.0
    again, _, _ = run_episodes(
        model, make_env("Pendulum-v1", 2, 0, normalize=False), 3, True, "acceleration"
    )
    assert again == returns
