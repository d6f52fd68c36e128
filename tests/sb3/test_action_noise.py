import numpy as np
import pytest
from stable_baselines3 import TD3

from perlin_rl.noise import make_noise
from perlin_rl.sb3 import ProcessActionNoise

from .helpers import SpyNoise, pendulum_vec


def test_noise_is_sigma_times_the_process_step_per_env():
    noise = ProcessActionNoise(make_noise("perlin", (3, 2), seed=5), sigma=[0.1, 0.3])
    reference = make_noise("perlin", (3, 2), seed=5)
    for _ in range(4):
        np.testing.assert_allclose(noise(), np.array([0.1, 0.3]) * reference.sample(), rtol=1e-6)
    noise.reset([2])
    reference.reset([2])
    np.testing.assert_allclose(noise(), np.array([0.1, 0.3]) * reference.sample(), rtol=1e-6)
    assert noise.n_envs == 3
    assert "sigma=[0.1" in repr(noise) and "perlin" in repr(noise)


def test_td3_resets_each_env_stream_at_its_episode_end():
    spy = SpyNoise((2, 1), seed=0)
    model = TD3(
        "MlpPolicy",
        pendulum_vec([3, 5]),
        action_noise=ProcessActionNoise(spy, sigma=0.2),
        learning_starts=1000,
        seed=0,
    )
    model.learn(2 * 15)
    expected = [(0, None)]  # SB3 resets all streams when learn starts
    expected += [(t, [i]) for t in range(1, 16) for i, limit in enumerate((3, 5)) if t % limit == 0]
    assert spy.resets == expected


@pytest.mark.parametrize(
    ("sigma", "message"),
    [(0.0, "finite and > 0"), (np.inf, "finite and > 0"), ([0.1, 0.2, 0.3], "one value per")],
)
def test_bad_sigma_is_a_value_error(sigma, message):
    with pytest.raises(ValueError, match=message):
        ProcessActionNoise(make_noise("white", (2, 2), seed=0), sigma=sigma)


def test_a_process_without_an_env_axis_is_a_value_error():
    with pytest.raises(ValueError, match=r"must be \(n_envs, action_dim\)"):
        ProcessActionNoise(make_noise("white", 2, seed=0))
