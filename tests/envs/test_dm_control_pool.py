"""The jax engine's dm_control pool (`envs/dm_control_pool.py`): SB3's gymnasium envs, batched."""

from __future__ import annotations

import gc

import numpy as np
import pytest

from perlin_rl.envs import make_single_env
from perlin_rl.envs.dm_control_pool import DmControlEnvs, DmControlPool
from perlin_rl.envs.dmc_pool import DM_CONTROL_TASKS, DMC_EPISODE_STEPS, DmcPool
from perlin_rl.jax.envs.host_env import dmc_host_env


def test_the_pool_steps_as_the_gymnasium_envs_across_an_episode_end_and_ends_its_workers() -> None:
    # Two workers, holding one env and two (a seed repeats, as same-seed lanes of two noises
    # do); the references are the envs SB3 trains on.
    seeds = [21, 22, 21]
    pool = DmControlPool("finger-spin", seeds, processes=2)
    references = [make_single_env("dmc/finger-spin", s) for s in seeds]
    first = pool.reset()
    np.testing.assert_array_equal(
        first, np.stack([env.reset(seed=s)[0] for env, s in zip(references, seeds, strict=True)])
    )
    rng = np.random.default_rng(5)
    for t in range(DMC_EPISODE_STEPS + 3):
        actions = rng.uniform(-1, 1, (3, 2))
        obs, reward, terminated, truncated, final = pool.step(actions)
        for i, env in enumerate(references):
            last, r, term, trunc, _ = env.step(actions[i].astype(np.float32))
            np.testing.assert_array_equal(final[i], last)
            assert (reward[i], terminated[i], truncated[i]) == (r, term, trunc)
            np.testing.assert_array_equal(obs[i], env.reset()[0] if term or trunc else last)
        assert truncated.all() == (t == DMC_EPISODE_STEPS - 1) and not terminated.any()
    assert not np.array_equal(first, obs)
    np.testing.assert_array_equal(first[0], first[2])
    # A dropped pool (the engine drops one per program call) ends its worker processes.
    processes = list(pool._step._processes)
    assert len(processes) == 2 and all(p.poll() is None for p in processes)
    del pool
    gc.collect()
    assert all(p.wait(timeout=30) == 0 for p in processes)


def test_the_jax_engine_steps_dm_control_only_where_envpool_differs() -> None:
    assert sorted(DM_CONTROL_TASKS) == ["finger-spin", "finger-turn_hard"]
    assert isinstance(dmc_host_env("finger-turn_hard").make_pool([0]), DmControlPool)
    assert isinstance(dmc_host_env("cheetah-run").make_pool([0]), DmcPool)


def test_bad_pools_are_refused() -> None:
    with pytest.raises(ValueError, match=r"no host version of dmc task 'finger-twirl' for the jax"):
        DmControlPool("finger-twirl", [0])
    envs = DmControlEnvs("finger-spin")
    envs(np.array([3, 3]), np.ones(2, bool), np.zeros((2, 0)))
    with pytest.raises(ValueError, match="a call of 3 rows for 2 envs"):
        envs(np.array([3, 3, 4]), np.ones(3, bool), np.zeros((3, 0)))
