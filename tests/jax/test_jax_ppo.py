import numpy as np
import pytest

from perlin_rl.jax.ppo.trainer import ppo_settings, train_many


def test_settings_are_table_1_under_both_readings() -> None:
    total, per_env = ppo_settings("base", "total"), ppo_settings("base", "per_env")
    assert (total["num_envs"], total["num_steps"], total["num_minibatches"]) == (4, 512, 16)
    assert (per_env["num_steps"], per_env["num_minibatches"]) == (2048, 64)
    assert total["learning_rate"] == 2.5e-4 and total["clip_eps"] == 0.2
    assert total["num_epochs"] == 10 and total["gae_lambda"] == 0.95
    assert total["norm_obs"] and total["norm_reward"] and total["log_std_init"] == 0.0


@pytest.mark.slow
def test_two_seeds_by_two_noises_train_in_one_program() -> None:
    runs = train_many(
        "MountainCarContinuous-v0",
        ["perlin", "white"],
        [0, 1],
        4096,
        eval_every=2048,
        eval_episodes=2,
    )
    ev = runs.evaluations
    # One evaluation at step 0 and one per 2048 steps, for each of the 2 x 2 lanes.
    assert ev.return_mean.shape == (2, 2, 3)
    np.testing.assert_array_equal(ev.timestep[0, 0], [0, 2048, 4096])
    assert runs.timesteps == 4096
    # Untrained policies: the same seed starts from the same networks under both noises.
    np.testing.assert_allclose(ev.return_mean[0, :, 0], ev.return_mean[1, :, 0], rtol=1e-5)
    # Episodes last at most 999 steps: 1024 steps of each of 4 envs end at least 4.
    assert np.all(ev.train_episodes[..., -1] >= 4)
    # Perlin's executed actions are far smoother than white's (MSJ about 2 std^2 for white).
    assert np.all(ev.msj[0, :, 0] < 0.5 * ev.msj[1, :, 0])
    assert np.all(ev.train_jerk_sum[0, :, -1] / ev.train_jerk_count[0, :, -1] < 0.3)
    assert np.all(np.isfinite(ev.return_mean)) and np.all(ev.success_rate <= 1)
