import gymnasium as gym
import numpy as np
import pytest

import perlin_rl.envs  # noqa: F401
from perlin_rl.envs.exploration_box import ExplorationBox


def test_velocity_step_and_clip_at_the_walls():
    env = ExplorationBox(half_width=1.0, max_step=0.02)
    obs, info = env.reset(options={"position": (0.99, -0.5)})
    np.testing.assert_array_equal(obs, [0.99, -0.5])
    obs, *_ = env.step(np.array([0.5, 1.0]))
    np.testing.assert_allclose(obs, [1.0, -0.48])
    for _ in range(10):
        obs, reward, term, trunc, info = env.step(np.array([5.0, -1.0]))  # clipped to [-1, 1]
    np.testing.assert_allclose(obs, [1.0, -0.68])
    np.testing.assert_array_equal(info["position"], obs)
    assert (reward, term, trunc) == (0.0, False, False)
    env.reset(options={"position": (-1.0, -1.0)})
    obs, *_ = env.step(np.array([-1.0, -1.0]))
    np.testing.assert_array_equal(obs, [-1.0, -1.0])


def test_acceleration_mode_stops_at_a_wall():
    env = ExplorationBox(max_step=0.1, actions_are="acceleration")
    obs, _ = env.reset(options={"position": (0.8, 0.0)})
    assert obs.shape == (4,)
    for _ in range(5):
        obs, *_ = env.step(np.array([1.0, 0.5]))
    # v_x saturates at 0.1 and the wall at 1.0 stops it; v_y keeps growing to its 0.1 cap.
    np.testing.assert_allclose(obs[[0, 2]], [1.0, 0.0])
    np.testing.assert_allclose(obs[3], 0.1)
    assert env.observation_space.contains(obs)


def test_registered_box_and_bad_arguments():
    env = gym.make("PerlinRL/ExplorationBox-v0")
    assert env.spec.max_episode_steps == 1000
    _obs, info = env.reset(seed=0)
    np.testing.assert_array_equal(info["position"], [0.0, 0.0])
    with pytest.raises(ValueError, match=r"unknown actions_are 'jerk'.*acceleration, velocity"):
        ExplorationBox(actions_are="jerk")
    with pytest.raises(ValueError, match="inside the box"):
        ExplorationBox().reset(options={"position": (2.0, 0.0)})
