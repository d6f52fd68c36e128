import numpy as np
import pytest

from perlin_rl.metrics import mean_squared_jerk
from perlin_rl.sb3.smoothness import RunningJerk


def _feed(actions: np.ndarray, dones: np.ndarray) -> RunningJerk:
    jerk = RunningJerk(actions.shape[1])
    for step_actions, step_dones in zip(actions, dones, strict=True):
        jerk.update(step_actions, step_dones)
    return jerk


def test_equals_mean_squared_jerk_within_one_episode():
    actions = np.random.default_rng(0).normal(size=(50, 3, 2))
    jerk = _feed(actions, np.zeros((50, 3), dtype=bool))
    expected = [mean_squared_jerk(actions[:, env]) for env in range(3)]
    np.testing.assert_allclose(jerk.per_env(), expected, rtol=1e-12)
    assert jerk.value() == pytest.approx(np.mean(expected), rel=1e-12)


def test_no_jerk_across_an_episode_boundary():
    actions = np.random.default_rng(1).normal(size=(20, 2, 1))
    dones = np.zeros((20, 2), dtype=bool)
    dones[7, 0] = True  # env 0: episodes are steps 0..7 and 8..19
    jerk = _feed(actions, dones)
    first, second = actions[:8, 0, 0], actions[8:, 0, 0]
    pooled = (np.sum(np.diff(first) ** 2) + np.sum(np.diff(second) ** 2)) / (7 + 11)
    assert jerk.per_env()[0] == pytest.approx(pooled, rel=1e-12)
    assert jerk.per_env()[1] == pytest.approx(mean_squared_jerk(actions[:, 1]), rel=1e-12)


def test_constant_actions_have_zero_jerk_even_with_jumps_at_episode_ends():
    actions = np.repeat(np.arange(10.0)[:, None, None], 2, axis=1)  # value changes every step
    actions[:] = np.floor(np.arange(10) / 5)[:, None, None]  # 0 for steps 0-4, 1 after
    dones = np.zeros((10, 2), dtype=bool)
    dones[4] = True
    assert _feed(actions, dones).value() == 0.0


def test_clear_keeps_the_last_action_and_empty_is_none():
    jerk = RunningJerk(1)
    assert jerk.value() is None
    jerk.update(np.array([[0.0]]), np.array([False]))
    jerk.update(np.array([[1.0]]), np.array([False]))
    jerk.clear()
    assert jerk.value() is None
    jerk.update(np.array([[3.0]]), np.array([False]))
    assert jerk.value() == 4.0
