import numpy as np
import pytest
from stable_baselines3 import PPO

from perlin_rl.envs import make_env
from perlin_rl.experiments.evaluation import JerkMeter, run_episodes
from perlin_rl.metrics import mean_squared_jerk


@pytest.mark.parametrize("actions_are", ["acceleration", "velocity"])
def test_the_meter_matches_mean_squared_jerk_on_one_episode(actions_are):
    actions = np.random.default_rng(0).normal(size=(30, 1, 2))
    meter = JerkMeter(1, actions_are)
    for step in actions:
        meter.update(step, np.array([False]))
    assert meter.value() == pytest.approx(mean_squared_jerk(actions, actions_are=actions_are))


def test_the_meter_never_takes_a_jerk_across_an_episode_end():
    # Env 0 runs two episodes of 10 steps with a jump between them; env 1 one smooth ramp.
    first, second = np.zeros((10, 1)), np.full((10, 1), 100.0)
    ramp = np.arange(20.0)[:, None]
    meter = JerkMeter(2, "acceleration")
    for t in range(20):
        actions = np.stack([(first if t < 10 else second)[t % 10], ramp[t]])
        meter.update(actions, np.array([t == 9, False]))
    # Env 0: no jerk inside either episode; env 1: a jerk of 1 at every step.
    assert meter.value() == pytest.approx(0.5)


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
