"""The JAX envs by env id: `make_jax_env` and `JAX_ENV_IDS`.

The mazes' module (which compiles the Point's MuJoCo model, from the `envs` extra) and the DMC
tasks' host env (envpool, the `envpool` extra) are imported only when one of them is asked for.
"""

from __future__ import annotations

import inspect
import os
from collections.abc import Callable
from typing import Any

from gymnax.environments.environment import Environment, EnvParams

from perlin_rl.envs.dmc_pool import DM_CONTROL_TASKS, DMC_OBSERVATION_KEYS
from perlin_rl.envs.mujoco_maze.agents import HOST_AGENTS
from perlin_rl.envs.mujoco_maze.registration import MUJOCO_MAZE_IDS
from perlin_rl.extras import extra_needed, installed_version


def _mountain_car() -> Environment:
    from perlin_rl.jax.envs.mountain_car import MountainCarContinuous

    return MountainCarContinuous()


def _point_maze(random_goal: bool) -> Callable[..., Environment]:
    def make(
        observe_goal: bool | None = None, contacts: bool = True, observe_velocity: bool = True
    ) -> Environment:
        with extra_needed("the JAX v1 mazes", "envs"):
            from perlin_rl.jax.envs.point_maze import PointMaze

        return PointMaze(random_goal, observe_goal, contacts, observe_velocity)

    return make


def _mujoco_maze(gym_id: str) -> Callable[..., Environment]:
    def make(contacts: bool = True) -> Environment:
        with extra_needed("the JAX MujocoMaze tasks", "envs"):
            from perlin_rl.jax.envs.maze_host import MujocoMazeHost

        return MujocoMazeHost(gym_id, contacts=contacts, host_workers=os.cpu_count() or 1)

    return make


def _dmc(task: str) -> Callable[[], Environment]:
    def make() -> Environment:
        from perlin_rl.jax.envs.host_env import dmc_host_env

        return dmc_host_env(task)

    return make


_ENVS: dict[str, Callable[..., Environment]] = {
    "MountainCarContinuous-v0": _mountain_car,
    "PerlinRL/MazeStatic-v1": _point_maze(random_goal=False),
    "PerlinRL/MazeRandomGoal-v1": _point_maze(random_goal=True),
    **{
        gym_id: _mujoco_maze(gym_id)
        for gym_id, kwargs in MUJOCO_MAZE_IDS.items()
        if kwargs["agent"] in HOST_AGENTS
    },
    **{f"dm_control/{task}-v0": _dmc(task) for task in DMC_OBSERVATION_KEYS},
}

JAX_ENV_IDS: tuple[str, ...] = tuple(_ENVS)
"""The gymnasium ids that have a JAX version."""


def jax_gym_id(env_id: str) -> str:
    """Return the gymnasium id of an env id as the harness takes it (`perlin_rl.envs` ids).

    :param env_id: ``"<suite>/<task>"`` (``"mazes/MazeStatic-v1"``) or a gymnasium id
    :raises ValueError: a suite prefix with a task the suite does not hold
    """
    from perlin_rl.envs.suites import resolve

    suite, task = resolve(env_id)
    return task if suite is None else suite.gym_id(task)


def jax_env_kwargs(env_id: str) -> tuple[str, ...]:
    """Return the keyword arguments the JAX version of an env takes (its gymnasium env's too).

    :param env_id: one of JAX_ENV_IDS, or its ``"<suite>/<task>"`` id
    """
    return tuple(inspect.signature(_ENVS[_known(env_id)]).parameters)


def _known(env_id: str) -> str:
    gym_id = jax_gym_id(env_id)
    if gym_id not in _ENVS:
        raise ValueError(f"no JAX version of env {env_id!r}; choose one of: {', '.join(_ENVS)}")
    return gym_id


def make_jax_env(env_id: str, **env_kwargs: Any) -> tuple[Environment, EnvParams]:
    """Return a JAX env and its default parameters: the physics of the gymnasium env of the id.

    :param env_id: one of JAX_ENV_IDS, or its ``"<suite>/<task>"`` id (``"mazes/MazeStatic-v1"``)
    :param env_kwargs: keyword arguments of the env, as `gymnasium.make` takes them (the v1
        mazes: ``contacts``, ``observe_velocity``); `jax_env_kwargs` lists them
    :raises ValueError: an id without a JAX version, or a keyword the JAX env does not take
    """
    gym_id = _known(env_id)
    allowed = jax_env_kwargs(gym_id)
    unknown = sorted(set(env_kwargs) - set(allowed))
    if unknown:
        raise ValueError(
            f"the JAX version of {env_id!r} takes no env_kwarg {', '.join(map(repr, unknown))}; "
            f"choose one of: {', '.join(allowed) or '(none)'}"
        )
    env = _ENVS[gym_id](**env_kwargs)
    return env, env.default_params


def _version(distribution: str) -> str:
    return installed_version(distribution) or "not installed"


def physics_of(env_id: str, **env_kwargs: Any) -> str:
    """Return what steps an env's physics in the jax engine, with its versions (for a store).

    :param env_id: one of JAX_ENV_IDS, or its ``"<suite>/<task>"`` id
    :param env_kwargs: the env's keyword arguments (the mazes' ``contacts``)
    :raises ValueError: an id without a JAX version
    """
    gym_id = _known(env_id)
    mujoco = f"MuJoCo {_version('mujoco')}"
    if gym_id == "MountainCarContinuous-v0":
        return "JAX (gymnasium's equations)"
    if gym_id.startswith("dm_control/"):
        task = gym_id.removeprefix("dm_control/").removesuffix("-v0")
        if task in DM_CONTROL_TASKS:
            return f"dm_control {_version('dm-control')} on {mujoco}, in host processes"
        return f"envpool {_version('envpool')}'s C++ port (its own MuJoCo build)"
    contacts = env_kwargs.get("contacts", True)
    if gym_id.startswith("PerlinRL/") and not contacts:
        return "JAX, MuJoCo's step without contacts in closed form"
    return f"{mujoco} on the host, " + ("with its contacts" if contacts else "contacts off")
