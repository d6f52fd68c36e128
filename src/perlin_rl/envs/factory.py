"""Build any env of the suites, or any gymnasium env, by id as a seeded SB3 VecEnv.

Dict observations are flattened for MlpPolicy; normalisation follows the suite's preset.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from typing import Any

import gymnasium as gym
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecNormalize

from perlin_rl.envs.presets import normalization
from perlin_rl.envs.suites import SUITES, Suite, did_you_mean, resolve, suite_of
from perlin_rl.envs.wrappers import SuccessInfo
from perlin_rl.silencers import glfw_display_error_ignored, import_notices_dropped

_NOT_BY_GYM_MAKE = ("pybullet", "metaworld")


def check_env_kwargs(env_id: str, env_kwargs: Mapping[str, Any]) -> None:
    """Check that an env takes these keyword arguments, without building it.

    The names are checked against the signature of the env's gymnasium entry point (and
    ``gymnasium.make``'s own); an entry point taking ``**kwargs``, or an id not yet in
    gymnasium's registry (dm_control's, registered when the env is built), is not checked here.

    :param env_id: ``"<suite>/<task>"`` or any gymnasium id.
    :param env_kwargs: keyword arguments of ``gymnasium.make``.
    :raises ValueError: pybullet and metaworld envs with any, or a name the env does not take,
        naming the ones it takes.
    """
    if not env_kwargs:
        return
    suite, task = resolve(env_id)
    if suite is not None and suite.name in _NOT_BY_GYM_MAKE:
        raise ValueError(f"suite '{suite.name}' takes no env_kwargs, got: {', '.join(env_kwargs)}")
    gym_id = task if suite is None else suite.gym_id(task)
    if gym_id not in gym.registry:
        return
    entry = gym.spec(gym_id).entry_point
    creator = gym.envs.registration.load_env_creator(entry) if isinstance(entry, str) else entry
    taken = [inspect.signature(creator).parameters, inspect.signature(gym.make).parameters]
    if any(p.kind is p.VAR_KEYWORD for p in taken[0].values()):
        return
    by_name = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
    names = [n for params in taken for n, p in params.items() if p.kind in by_name and n != "id"]
    for key in env_kwargs:
        if key not in names:
            raise ValueError(
                f"env '{env_id}' takes no env_kwarg '{key}'; choose one of: {', '.join(names)}"
            )


def _build(suite: Suite | None, task: str, seed: int, env_kwargs: dict[str, Any]) -> gym.Env:
    if suite is None:
        try:
            return gym.make(task, **env_kwargs)
        except gym.error.UnregisteredEnv as err:
            known = [env for ids in SUITES.values() for env in ids] + list(gym.registry)
            raise ValueError(
                f"unknown env '{task}' ({err}){did_you_mean(task, known)}; use a gymnasium id "
                f"or an env of a suite (see docs/envs.md), choose one of the suites: "
                f"{', '.join(SUITES)}"
            ) from None
    suite.check_installed()
    if suite.name == "pybullet":
        from perlin_rl.envs.pybullet_compat import make_bullet_env

        return make_bullet_env(task)
    if suite.name == "metaworld":
        from perlin_rl.envs.metaworld_compat import make_metaworld_env

        return make_metaworld_env(task, seed)
    if suite.name == "dmc":
        # Registers dm_control/* with gymnasium; dm_control tries a GLFW renderer as it loads.
        with glfw_display_error_ignored():
            import shimmy  # noqa: F401
    if suite.name == "d4rlmaze":
        with import_notices_dropped():
            import gymnasium_robotics

        gym.register_envs(gymnasium_robotics)
        return SuccessInfo(gym.make(suite.gym_id(task), **env_kwargs))
    return gym.make(suite.gym_id(task), **env_kwargs)


def make_single_env(env_id: str, seed: int = 0, **env_kwargs: Any) -> gym.Env:
    """One env of an id, observations flattened, its action space seeded (not yet reset).

    :param env_id: ``"<suite>/<task>"`` (see ``SUITES``) or any gymnasium id.
    :param seed: seeds the action space (and Meta-World's task variations); the env itself is
        seeded by its first ``reset(seed=...)``, which the VecEnv of :func:`make_env` does.
    :param env_kwargs: keyword arguments of ``gymnasium.make`` (none for pybullet and
        metaworld, which are not built by it).
    :raises ValueError: an unknown env id, listing the suites' ids, or env_kwargs the env does
        not take (:func:`check_env_kwargs`).
    :raises ImportError: a suite's dependency missing, naming the ``pip install``.
    """
    suite, task = resolve(env_id)
    check_env_kwargs(env_id, env_kwargs)
    env = _build(suite, task, seed, env_kwargs)
    if isinstance(env.observation_space, gym.spaces.Dict):
        env = gym.wrappers.FlattenObservation(env)
    env.action_space.seed(seed)
    return env


def make_env(
    env_id: str,
    n_envs: int = 1,
    seed: int = 0,
    normalize: bool | None = None,
    env_kwargs: dict[str, Any] | None = None,
    monitor: bool = True,
) -> VecEnv:
    """``n_envs`` copies of an env in an SB3 ``DummyVecEnv``, env ``i`` seeded with ``seed + i``.

    :param env_id: ``"<suite>/<task>"`` (see ``SUITES``) or any gymnasium id (a suite's own
        gymnasium id gets that suite's normalisation; others the base table's).
    :param n_envs: the number of envs; the presets assume 4.
    :param seed: env ``i`` is reset with ``seed + i`` and its action space seeded likewise.
    :param normalize: None: as the suite's preset says (:func:`normalization`: observations and
        rewards for every table); True: the same settings whatever the suite; False: raw.
    :param env_kwargs: keyword arguments of ``gymnasium.make`` for each env.
    :param monitor: wrap each env in SB3's ``Monitor`` (episode returns and lengths, and
        ``is_success`` where the env reports it).
    :raises ValueError: an unknown env id, or ``n_envs < 1``.
    """
    if n_envs < 1:
        raise ValueError(f"n_envs={n_envs} must be at least 1")
    resolve(env_id)
    kwargs = dict(env_kwargs or {})

    def thunk(i: int) -> Callable[[], gym.Env]:
        def build() -> gym.Env:
            env = make_single_env(env_id, seed + i, **kwargs)
            return Monitor(env, info_keywords=()) if monitor else env

        return build

    venv: VecEnv = DummyVecEnv([thunk(i) for i in range(n_envs)])
    venv.seed(seed)
    if normalize is False:
        return venv
    return VecNormalize(venv, **normalization(suite_of(env_id)))
