import re

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import VecNormalize

from perlin_rl.envs import REGISTERED_IDS, SUITES, make_env, make_single_env


def _in_space(space, obs):
    return all(space.contains(o.astype(space.dtype)) for o in obs)


# The MujocoMaze port's ids are all built in tests/envs/test_mujoco_maze_env.py; one per agent here.
_SAMPLED_IDS = [i for i in REGISTERED_IDS if not i.startswith("MujocoMaze/")] + [
    "MujocoMaze/PointUMaze-v0",
    "MujocoMaze/AntUMaze-v0",
    "MujocoMaze/SwimmerUMaze-v0",
]


@pytest.mark.parametrize("env_id", _SAMPLED_IDS)
def test_registered_envs_reset_and_step_flattened(env_id):
    venv = make_env(env_id, n_envs=2, seed=0, normalize=False)
    obs = venv.reset()
    assert obs.ndim == 2 and _in_space(venv.observation_space, obs)
    for _ in range(3):
        obs, reward, _done, _infos = venv.step(np.stack([venv.action_space.sample()] * 2))
    assert _in_space(venv.observation_space, obs) and reward.shape == (2,)


@pytest.mark.parametrize("suite", list(SUITES))
def test_first_env_of_every_suite_resets_and_steps(suite):
    env_id = SUITES[suite][0]
    venv = make_env(env_id, n_envs=2, seed=0, normalize=False)
    obs = venv.reset()
    assert isinstance(venv.observation_space, gym.spaces.Box)
    assert obs.shape == (2, *venv.observation_space.shape)
    assert _in_space(venv.observation_space, obs)
    obs, reward, _done, infos = venv.step(np.stack([venv.action_space.sample()] * 2))
    assert _in_space(venv.observation_space, obs) and np.all(np.isfinite(reward))
    if suite in ("mazes", "mujocomaze", "d4rlmaze", "metaworld"):
        assert all(isinstance(i["is_success"], bool) for i in infos)
    venv.close()


def test_seeds_are_distinct_per_env_and_reproducible():
    a = make_env("MountainCarContinuous-v0", n_envs=3, seed=7, normalize=False)
    b = make_env("MountainCarContinuous-v0", n_envs=3, seed=7, normalize=False)
    oa, ob = a.reset(), b.reset()
    np.testing.assert_array_equal(oa, ob)
    assert len({float(x) for x in oa[:, 0]}) == 3  # seed + i: a different start per env
    single = gym.make("MountainCarContinuous-v0")
    np.testing.assert_allclose(oa[1], single.reset(seed=8)[0])
    s1, s2 = make_single_env("Pendulum-v1", seed=5), make_single_env("Pendulum-v1", seed=5)
    np.testing.assert_array_equal(s1.action_space.sample(), s2.action_space.sample())


def test_normalization_follows_the_preset():
    venv = make_env("dmc/cartpole-swingup_sparse", n_envs=2, seed=0)
    assert isinstance(venv, VecNormalize) and venv.norm_obs and venv.norm_reward
    assert venv.observation_space.shape == (5,)
    assert not isinstance(make_env("Pendulum-v1", normalize=False), VecNormalize)


def test_bullet_adapter_is_seeded():
    env = make_single_env("pybullet/HopperBulletEnv-v0", seed=0)
    first = env.reset(seed=11)[0]
    env.step(env.action_space.sample())
    np.testing.assert_array_equal(env.reset(seed=11)[0], first)
    assert isinstance(env, gym.wrappers.TimeLimit) and env._max_episode_steps == 1000
    env.close()


def test_metaworld_is_seeded_with_500_steps():
    a = make_single_env("metaworld/reach-v3", seed=4)
    b = make_single_env("metaworld/reach-v3", seed=4)
    np.testing.assert_array_equal(a.reset(seed=4)[0], b.reset(seed=4)[0])
    steps = 0
    truncated = terminated = False
    while not (truncated or terminated):
        *_, terminated, truncated, info = a.step(np.zeros(4, dtype=np.float32))
        steps += 1
    assert steps == 500 and truncated and isinstance(info["is_success"], bool)


def test_bad_ids():
    with pytest.raises(
        ValueError, match=r"unknown env 'NoSuchEnv-v9'.*choose one of the suites: .*dmc"
    ):
        make_env("NoSuchEnv-v9")
    with pytest.raises(ValueError, match="unknown env 'metaworld/reach-v2'"):
        make_env("metaworld/reach-v2")
    with pytest.raises(ValueError, match="takes no env_kwargs, got: render_mode"):
        make_env("metaworld/reach-v3", env_kwargs={"render_mode": "human"})
    with pytest.raises(ValueError, match="n_envs=0"):
        make_env("Pendulum-v1", n_envs=0)
    with pytest.raises(
        ValueError, match="env 'Pendulum-v1' takes no env_kwarg 'gravity'; choose one of: render_"
    ):
        make_env("Pendulum-v1", env_kwargs={"gravity": 9.0})


def test_env_kwargs_reach_every_env_and_gymnasium_make_takes_its_own():
    venv = make_env(
        "mazes/MazeStatic-v1", n_envs=2, normalize=False, env_kwargs={"contacts": False}
    )
    assert [env.unwrapped.contacts for env in venv.envs] == [False, False]
    short = make_env("Pendulum-v1", n_envs=1, env_kwargs={"max_episode_steps": 3, "g": 1.0})
    short.reset()
    assert short.envs[0].unwrapped.g == 1.0
    dones = [short.step(np.zeros((1, 1), dtype=np.float32))[2][0] for _ in range(3)]
    assert dones == [False, False, True]


class _KeywordOnlyEnv(gym.Env):
    def __init__(self, *, size: int = 1) -> None:
        self.size = size
        self.observation_space = gym.spaces.Box(-1.0, 1.0, (size,))
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,))


def test_keyword_only_arguments_of_an_entry_point_are_taken():
    gym.register("PerlinRLTest/KeywordOnly-v0", entry_point=_KeywordOnlyEnv)
    try:
        env = make_single_env("PerlinRLTest/KeywordOnly-v0", size=3)
        assert env.unwrapped.size == 3
        with pytest.raises(ValueError, match="takes no env_kwarg 'width'; choose one of: size,"):
            make_single_env("PerlinRLTest/KeywordOnly-v0", width=3)
    finally:
        del gym.registry["PerlinRLTest/KeywordOnly-v0"]


def test_an_unknown_namespaced_id_is_one_short_line():
    with pytest.raises(ValueError, match="unknown env 'MujocoMaze/Nope-v0'") as caught:
        make_env("MujocoMaze/Nope-v0")
    assert len(str(caught.value)) < 400 and "\n" not in str(caught.value)
    assert "choose one of the suites: mountaincar, mazes" in str(caught.value)
    with pytest.raises(ValueError, match=re.escape("(did you mean MujocoMaze/PointSimpleRoom-v0")):
        make_env("MujocoMaze/PointSimpleRom-v0")
