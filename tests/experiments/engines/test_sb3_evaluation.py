import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.logger import Logger

from perlin_rl.envs import make_env
from perlin_rl.experiments.engines.sb3_evaluation import EvaluationCallback, run_episodes
from perlin_rl.sb3.callbacks import STD_KEY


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


def test_the_logged_std_needs_no_private_last_obs():
    logger, values = Logger(folder=None, output_formats=[]), []

    class WithoutLastObs(EvaluationCallback):
        def _on_rollout_end(self) -> None:
            last_obs = self.model.__dict__.pop("_last_obs")  # SB3's private, not read
            try:
                super()._on_rollout_end()
            finally:
                self.model._last_obs = last_obs
            values.append(self.logger.name_to_value[STD_KEY])

    env = make_env("Pendulum-v1", n_envs=2, seed=0, normalize=False)
    model = PPO("MlpPolicy", env, n_steps=32, batch_size=64, n_epochs=1, seed=0)
    model.set_logger(logger)
    eval_env = make_env("Pendulum-v1", 1, 1, normalize=False)
    callback = WithoutLastObs(eval_env, 64, 1, "acceleration")
    model.learn(64, callback=callback)
    # One rollout, logged before its update: exp(log_std_init) = 1, beside its train record.
    assert values == [pytest.approx(1.0, rel=1e-6)]
    assert [r.kind for r in callback.records].count("train") == 1
