"""JerkMeter: the streaming mean squared jerk, equal to the batch one on every episode."""

import numpy as np
import pytest

from perlin_rl.metrics import JerkMeter, mean_squared_jerk


def _feed(actions: np.ndarray, dones: np.ndarray, actions_are: str = "acceleration") -> JerkMeter:
    jerk = JerkMeter(actions.shape[1], actions_are)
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
    jerk = JerkMeter(1)
    assert jerk.value() is None
    jerk.update(np.array([[0.0]]), np.array([False]))
    jerk.update(np.array([[1.0]]), np.array([False]))
    jerk.clear()
    assert jerk.value() is None
    jerk.update(np.array([[3.0]]), np.array([False]))
    assert jerk.value() == 4.0


@pytest.mark.parametrize("actions_are", ["acceleration", "velocity"])
def test_the_meter_matches_mean_squared_jerk_on_one_episode(actions_are):
    actions = np.random.default_rng(0).normal(size=(30, 1, 2))
    meter = _feed(actions, np.zeros((30, 1), dtype=bool), actions_are)
    assert meter.value() == pytest.approx(mean_squared_jerk(actions, actions_are=actions_are))


def test_velocities_take_no_jerk_across_an_episode_end_and_inactive_envs_do_not_count():
    actions = np.random.default_rng(2).normal(size=(12, 2, 1))
    dones = np.zeros((12, 2), dtype=bool)
    dones[5, 0] = True  # env 0: episodes are steps 0..5 and 6..11
    meter = JerkMeter(2, "velocity")
    for t in range(12):
        meter.update(actions[t], dones[t], active=np.array([True, t < 6]))
    first, second = actions[:6, 0, 0], actions[6:, 0, 0]
    pooled = (np.sum(np.diff(first, 2) ** 2) + np.sum(np.diff(second, 2) ** 2)) / (4 + 4)
    assert meter.per_env()[0] == pytest.approx(pooled, rel=1e-12)
    assert meter.per_env()[1] == pytest.approx(
        mean_squared_jerk(actions[:6, 1], actions_are="velocity")
    )


def test_an_unknown_action_kind_is_one_line():
    with pytest.raises(
        ValueError, match="unknown actions_are 'jerk'; choose one of: acceleration, velocity"
    ):
        JerkMeter(1, "jerk")
