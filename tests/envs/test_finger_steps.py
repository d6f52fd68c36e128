"""`FingerSteps`: the finger tasks' steps without gymnasium's and dm_env's layers, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from dm_control.rl.control import PhysicsError

from perlin_rl.envs import make_single_env
from perlin_rl.envs.dmc_pool import DM_CONTROL_TASKS, DMC_EPISODE_STEPS
from perlin_rl.envs.finger_steps import FINGER_TASKS, FingerSteps


def test_every_task_the_engine_steps_on_dm_control_has_its_fast_steps() -> None:
    assert DM_CONTROL_TASKS <= FINGER_TASKS


@pytest.mark.parametrize("task", sorted(FINGER_TASKS))
def test_whole_episodes_equal_the_gymnasium_env_bit_for_bit(task: str) -> None:
    # Two envs of one seed: the reference steps through gymnasium, the other by FingerSteps;
    # both reset through gymnasium, so the second episode starts from the same next draw.
    # Seed 0's random actions bring turn_hard's tip onto its target (a reward of 1).
    reference, fast = (make_single_env(f"dmc/{task}", 0) for _ in range(2))
    steps = FingerSteps(fast)
    first = fast.reset(seed=0)[0]
    np.testing.assert_array_equal(first, reference.reset(seed=0)[0])
    steps.started()
    rng = np.random.default_rng(0)
    rewards = []
    for t in range(DMC_EPISODE_STEPS + 20):
        action = rng.uniform(-1, 1, 2).astype(np.float32)
        want, reward, terminated, truncated, _ = reference.step(action)
        got = steps.step(action)
        np.testing.assert_array_equal(got[0], want)
        assert got[1:] == (reward, terminated, truncated), t
        assert truncated == (t == DMC_EPISODE_STEPS - 1) and not terminated
        rewards.append(reward)
        if truncated:
            np.testing.assert_array_equal(fast.reset()[0], reference.reset()[0])
            steps.started()
    assert got[0].shape == first.shape and not np.array_equal(got[0], first)
    if task == "finger-turn_hard":
        assert sum(rewards) > 0  # the tip reached the target: the reward's branch was taken


def test_an_invalid_physics_state_raises_dm_controls_error() -> None:
    reference, fast = (make_single_env("dmc/finger-spin", 1) for _ in range(2))
    steps = FingerSteps(fast)
    for env in (reference, fast):
        env.reset(seed=1)
        env.unwrapped._env.physics.data.qvel[:] = np.nan
    with pytest.raises(PhysicsError) as raised:
        reference.step(np.zeros(2, np.float32))
    with pytest.raises(PhysicsError, match="Warning\\(s\\) raised: mjWARN_BADQPOS") as ours:
        steps.step(np.zeros(2, np.float32))
    assert str(ours.value) == str(raised.value)


def test_an_env_of_another_task_is_refused() -> None:
    with pytest.raises(ValueError, match="is not a finger task"):
        FingerSteps(make_single_env("dmc/cartpole-swingup", 0))
