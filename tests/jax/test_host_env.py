"""The jax engine's DMC tasks on envpool (`envs/dmc_pool.py`, `jax/envs/host_env.py`).

envpool cannot be set to a dm_control state, so its ports are checked against our gymnasium
env of the same id (dm_control through shimmy) by the law of whole episodes: the observation's
layout, 1000-step truncation, and the returns of fixed open-loop policies.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from perlin_rl.envs import make_single_env
from perlin_rl.envs.dmc_law import (
    LawCheck,
    check_law,
    check_observations,
    law_table,
    observation_names,
    observation_table,
)
from perlin_rl.envs.dmc_pool import DMC_EPISODE_STEPS, DMC_OBSERVATION_KEYS, DmcPool, dmc_spaces
from perlin_rl.envs.suites import SUITE_SPECS
from perlin_rl.jax.envs import JAX_ENV_IDS, make_jax_env
from perlin_rl.jax.envs.host_env import HostEnv


def test_every_dmc_task_has_a_host_env() -> None:
    tasks = SUITE_SPECS["dmc"].tasks
    assert set(tasks) == set(DMC_OBSERVATION_KEYS)
    assert {f"dm_control/{t}-v0" for t in tasks} <= set(JAX_ENV_IDS)


@pytest.mark.parametrize("task", sorted(DMC_OBSERVATION_KEYS))
def test_observation_layout_and_action_box_are_the_gymnasium_envs(task: str) -> None:
    reference = make_single_env(f"dmc/{task}")
    size, low, high = dmc_spaces(task)
    assert reference.observation_space.shape == (size,)
    np.testing.assert_array_equal(low, reference.action_space.low)
    np.testing.assert_array_equal(high, reference.action_space.high)
    # FlattenObservation of shimmy's dict: its keys in order, each flattened.
    inner = reference.unwrapped.observation_space
    assert tuple(inner.spaces) == DMC_OBSERVATION_KEYS[task]
    import envpool

    from perlin_rl.envs.dmc_pool import envpool_id

    spec = envpool.make_spec(envpool_id(task)).observation_space.spaces
    for key in DMC_OBSERVATION_KEYS[task]:
        assert int(np.prod(spec[key].shape)) == int(np.prod(inner.spaces[key].shape)), key


def test_episodes_truncate_at_1000_steps_with_the_final_observation_apart() -> None:
    pool = DmcPool("cartpole-swingup", [3, 4])
    first = pool.reset()
    for t in range(DMC_EPISODE_STEPS):
        obs, _, terminated, truncated, final = pool.step(np.full((2, 1), np.sin(t / 15)))
        assert not terminated.any()
        assert truncated.all() == (t == DMC_EPISODE_STEPS - 1)
        if t < DMC_EPISODE_STEPS - 1:
            np.testing.assert_array_equal(obs, final)
    # The last step hands back the next episode's first observation, the old one apart.
    assert not np.allclose(obs, final)
    assert np.abs(obs - first).max() < 0.5 < np.abs(final - first).max()
    again = DmcPool("cartpole-swingup", [4]).reset()
    np.testing.assert_array_equal(again[0], first[1])  # an env's resets are its seed's alone


@pytest.mark.slow
@pytest.mark.parametrize("task", ["cartpole-swingup", "point_mass-easy"])
def test_open_loop_returns_follow_the_gymnasium_envs_law(task: str) -> None:
    # Two fixed open-loop policies, 16 episodes each in both simulators from their own random
    # resets: the mean returns agree within 4.5 standard errors of their difference.
    for policy in ("zero", "sine"):
        check = check_law(task, policy, episodes=16, seed=100)
        assert check.envpool.shape == check.dm_control.shape == (16,)
        assert check.z() < 4.5, policy


def test_the_law_check_flags_different_returns() -> None:
    same = LawCheck(
        "cartpole-swingup", "zero", np.array([1.0, 2.0, 3.0]), np.array([1.5, 2.5, 2.0])
    )
    apart = LawCheck(
        "cartpole-swingup", "zero", np.array([10.0, 10.1, 9.9]), np.array([1.0, 1.1, 0.9])
    )
    exact = LawCheck("cartpole-swingup", "zero", np.full(3, 5.0), np.full(3, 5.0))
    assert same.z() < 1 and apart.z() > 50 and exact.z() == 0
    assert LawCheck("cartpole-swingup", "zero", np.full(3, 5.0), np.full(3, 6.0)).z() == np.inf
    table = law_table([same, apart])
    assert "z < 2.24" in table[0] and "agrees" in table[2] and "**differs**" in table[3]
    with pytest.raises(ValueError, match="unknown policy 'noisy'; choose one of: zero, sine"):
        check_law("cartpole-swingup", "noisy", 4)


def test_the_observation_check_tests_every_entry_and_reports_each_tasks_worst() -> None:
    checks = check_observations("point_mass-easy", episodes=3, seed=1)
    names = observation_names("point_mass-easy")
    assert names == ["position[0]", "position[1]", "velocity[0]", "velocity[1]"]
    assert [c.statistic for c in checks[:2]] == ["mean position[0]", "mean abs position[0]"]
    assert len(checks) == 8 and all(c.envpool.shape == c.dm_control.shape == (3,) for c in checks)
    assert all((c.envpool >= 0).all() for c in checks[1::2])  # means of absolute values
    apart = LawCheck("t", "sine", np.array([5.0, 5.1, 4.9]), np.array([1.0, 1.1, 0.9]), "mean x")
    table = observation_table([*checks, apart])
    assert "z < 2.77" in table[0] and "| point_mass-easy | 3 | 8 |" in table[2]
    assert table[3] == f"| t | 3 | 1 | {apart.z():.2f} | mean x | **differs** |"


def test_a_vmapped_batch_steps_as_its_lanes_alone() -> None:
    env, params = make_jax_env("dmc/cartpole-swingup")
    assert isinstance(env, HostEnv)

    def rollout(env: HostEnv, keys: jax.Array) -> np.ndarray:
        reset = jax.jit(jax.vmap(jax.vmap(env.reset, in_axes=(0, None)), in_axes=(0, None)))
        step = jax.jit(
            jax.vmap(jax.vmap(env.step, in_axes=(0, 0, 0, None)), in_axes=(0, 0, 0, None))
        )
        obs, state = reset(keys, params)
        seen = [np.asarray(obs)]
        for t in range(30):
            action = jnp.full((*keys.shape, 1), np.sin(t / 5.0))
            obs, state, *_ = step(keys, state, action, params)
            seen.append(np.asarray(obs))
        return np.stack(seen)

    keys = jax.random.split(jax.random.key(0), 6).reshape(3, 2)
    both = rollout(env, keys)
    alone = rollout(env.twin(), keys[1:2])
    assert both.shape == (31, 3, 2, 5)
    np.testing.assert_array_equal(both[:, 1:2], alone)
    assert not np.allclose(both[:, 0], both[:, 1])


DEVICE_0, DEVICE_1 = np.zeros(2, np.int32), np.ones(2, np.int32)


def test_a_step_the_host_did_not_expect_is_refused() -> None:
    env = make_jax_env("dmc/cartpole-swingup")[0]
    env._host_reset(DEVICE_0, np.zeros((2, 2), np.uint32))
    env._host_step(DEVICE_0, np.zeros(2, np.int32), np.zeros((2, 1), np.float32))
    with pytest.raises(RuntimeError, match="got a step out of order"):
        env._host_step(DEVICE_0, np.zeros(2, np.int32), np.zeros((2, 1), np.float32))
    with pytest.raises(RuntimeError, match="a batch of 3 envs for a pool of another size"):
        env._host_step(np.zeros(3, np.int32), np.ones(3, np.int32), np.zeros((3, 1), np.float32))
    # Each device has its own pool: device 1 was never reset.
    with pytest.raises(RuntimeError, match="stepped before its reset"):
        env._host_step(DEVICE_1, np.zeros(2, np.int32), np.zeros((2, 1), np.float32))


def test_the_committed_dmc_config_passes_the_engines_check() -> None:
    from pathlib import Path

    from perlin_rl.experiments.config.parsing import build_sweep_config
    from perlin_rl.experiments.engines.jax_engine import check_jax_sweep

    config = build_sweep_config(Path(__file__).parents[2] / "experiments" / "fig8b_dmc.yaml")
    assert len({run.env for run in config.runs()}) == 17
    check_jax_sweep(config)


def test_unknown_dmc_task_is_refused() -> None:
    with pytest.raises(ValueError, match=r"dmc task 'cheetah-fly' for the jax engine; choose"):
        DmcPool("cheetah-fly", [0])


def test_the_pools_build_time_is_counted_once_per_pool() -> None:
    built: list[int] = []

    def make_pool(seeds: list[int]) -> DmcPool:
        built.append(len(seeds))
        return DmcPool("cartpole-swingup", seeds)

    size, low, high = dmc_spaces("cartpole-swingup")
    env = HostEnv(make_pool, size, low, high, "dmc/cartpole-swingup")
    env._host_reset(DEVICE_0, np.zeros((2, 2), np.uint32))
    first = env.build_seconds
    env._host_reset(DEVICE_0, np.zeros((2, 2), np.uint32))
    assert built == [2] and first > 0 and env.build_seconds == first
    env.fresh()
    env._host_reset(np.zeros(3, np.int32), np.zeros((3, 2), np.uint32))
    assert built == [2, 3] and env.build_seconds > first


def test_a_fresh_start_closes_the_pools_it_drops() -> None:
    closed: list[int] = []

    class ClosingPool(DmcPool):
        def close(self) -> None:
            closed.append(self.n)

    size, low, high = dmc_spaces("cartpole-swingup")
    env = HostEnv(
        lambda seeds: ClosingPool("cartpole-swingup", seeds),
        size,
        low,
        high,
        "dmc/cartpole-swingup",
    )
    env._host_reset(DEVICE_0, np.zeros((2, 2), np.uint32))
    env._host_reset(np.ones(3, np.int32), np.zeros((3, 2), np.uint32))
    assert closed == []
    # dm_control's pools hold worker processes: the env outlives its program, they must not.
    env.fresh()
    assert sorted(closed) == [2, 3]
    env.fresh()
    assert sorted(closed) == [2, 3]


_TRAIN_ON_DEVICES = """
import os, sys
os.environ["XLA_FLAGS"] = "--xla_force_host_platform_device_count=" + sys.argv[2]
import numpy as np
from perlin_rl.jax.ppo.trainer import train_many
runs = train_many("dmc/cartpole-swingup", ["perlin"], [0, 1], 2048, eval_every=2048,
                  eval_episodes=1, samples="total")
np.save(sys.argv[1], np.stack([np.asarray(x) for x in runs.evaluations]))
"""


@pytest.mark.slow
def test_a_dmc_lane_trains_the_same_on_one_device_and_on_two(tmp_path) -> None:
    # Each device steps its own lanes' pool, and the host calls keep the program's order: the
    # evaluation before training is the one-device run's (to summation order: the noisy
    # episodes' returns differ in the last bit), the rest differs by float reassociation only.
    # Before both, the initial evaluation's episodes started from another reset.
    import os
    import subprocess
    import sys

    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    out = {}
    for devices in ("1", "2"):
        out[devices] = tmp_path / f"{devices}.npy"
        command = [sys.executable, "-c", _TRAIN_ON_DEVICES, str(out[devices]), devices]
        subprocess.run(command, env=env, check=True, timeout=600)
    one, two = np.load(out["1"]), np.load(out["2"])
    assert one.shape == two.shape == (11, 1, 2, 2)  # fields, noises, seeds, evaluations
    np.testing.assert_allclose(two[..., 0], one[..., 0], rtol=1e-6)
    np.testing.assert_allclose(two, one, rtol=1e-3, atol=1e-3)
