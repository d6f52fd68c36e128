"""PyBullet's locomotion envs (``pybullet_envs``, written for the old ``gym``) as gymnasium envs.

A registry shim makes ``pybullet_envs`` importable under gym 0.26, and an adapter the new API.
"""

from __future__ import annotations

import importlib
import warnings
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from perlin_rl.silencers import bullet_lines_dropped

_SPECS: dict[str, Any] = {}


def _import(module: str) -> Any:
    with warnings.catch_warnings():
        # pybullet_envs imports pkg_resources, which setuptools<81 still ships but flags.
        warnings.filterwarnings("ignore", "pkg_resources is deprecated", UserWarning)
        return importlib.import_module(module)


def bullet_specs() -> dict[str, Any]:
    """Return the old-gym specs that ``pybullet_envs`` registers, by id (imported once).

    ``pybullet_envs`` checks ``registry.env_specs``, the registry of gym < 0.26; gym 0.26's
    registry is a plain dict. It is imported against a dict that also answers ``env_specs``;
    the specs it adds are then copied into gym's own registry, which is put back.

    :raises ImportError: pybullet or gym missing, naming the ``pip install``.
    """
    if _SPECS:
        return _SPECS
    try:
        import gym.envs.registration as registration

        with bullet_lines_dropped():
            import pybullet  # noqa: F401

        # pybullet_envs needs pkg_resources, which setuptools 81 and later no longer ship.
        _import("pkg_resources")
    except ImportError as err:
        raise ImportError(
            "suite 'pybullet' needs pybullet and the old gym: "
            "pip install pybullet==3.2.7 gym==0.26.2 'setuptools<81'"
        ) from err

    class _Registry(dict):
        @property
        def env_specs(self) -> dict[str, Any]:
            return self

    original = registration.registry
    shim = _Registry(original)
    registration.registry = shim
    try:
        _import("pybullet_envs")
    finally:
        registration.registry = original
    added = {k: v for k, v in shim.items() if k not in original}
    original.update(added)
    _SPECS.update(added or {k: v for k, v in original.items() if "Bullet" in k})
    return _SPECS


def _to_gymnasium_box(space: Any) -> gym.spaces.Box:
    return gym.spaces.Box(
        np.asarray(space.low, dtype=np.float32),
        np.asarray(space.high, dtype=np.float32),
        dtype=np.float32,
    )


class BulletEnv(gym.Env[np.ndarray, np.ndarray]):
    """A ``pybullet_envs`` env behind the gymnasium API: the real Bullet physics, not MuJoCo's.

    The old env's ``seed`` / ``reset() -> obs`` / ``step -> (obs, reward, done, info)`` become
    gymnasium's ``reset(seed=) -> (obs, info)`` and ``step -> (obs, reward, terminated,
    truncated, info)``: ``done`` is a termination (the robot fell); time limits come from the
    ``TimeLimit`` that :func:`make_bullet_env` adds. Spaces are float32 Boxes.

    :param env_id: an id ``pybullet_envs`` registers, e.g. ``"HalfCheetahBulletEnv-v0"``.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": []}

    def __init__(self, env_id: str) -> None:
        specs = bullet_specs()
        if env_id not in specs:
            known = ", ".join(sorted(k for k in specs if "Bullet" in k))
            raise ValueError(f"unknown pybullet env '{env_id}'; choose one of: {known}")
        module, _, name = specs[env_id].entry_point.partition(":")
        self._env = getattr(_import(module), name)(**specs[env_id].kwargs)
        self.env_id = env_id
        self.observation_space = _to_gymnasium_box(self._env.observation_space)
        self.action_space = _to_gymnasium_box(self._env.action_space)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset the Bullet scene; a seed reseeds the old env's generator."""
        super().reset(seed=seed)
        if seed is not None:
            self._env.seed(seed)
        with bullet_lines_dropped():
            obs = self._env.reset()
        return np.asarray(obs, dtype=np.float32), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One Bullet step; the old ``done`` is the termination."""
        obs, reward, done, info = self._env.step(np.asarray(action, dtype=np.float32))
        return np.asarray(obs, dtype=np.float32), float(reward), bool(done), False, dict(info)

    def close(self) -> None:
        """Disconnect the Bullet client."""
        self._env.close()


def make_bullet_env(env_id: str) -> gym.Env:
    """Make a ``pybullet_envs`` env a gymnasium env with its registered time limit.

    :param env_id: as :class:`BulletEnv` takes.
    """
    env = BulletEnv(env_id)
    limit = bullet_specs()[env_id].max_episode_steps
    return gym.wrappers.TimeLimit(env, limit) if limit else env
