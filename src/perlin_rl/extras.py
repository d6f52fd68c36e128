"""The optional parts of perlin-rl, the pip extra each one needs, and the error naming it.

`pip install perlin-rl` brings only the noise and the metrics; a part whose extra is missing
raises `MissingExtraError` with the `pip install "perlin-rl[...]"` line to run.
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
from collections.abc import Iterator
from contextlib import contextmanager

EXTRA_MODULES: dict[str, tuple[str, ...]] = {
    "sb3": ("stable_baselines3", "sb3_contrib", "torch", "gymnasium"),
    "envs": (
        "mujoco",
        "gymnasium_robotics",
        "dm_control",
        "shimmy",
        "metaworld",
        "pybullet",
        "pybullet_envs",
        "gym",
        "pkg_resources",
    ),
    "figures": ("matplotlib", "gymnasium"),
    "experiments": (
        "rliable",
        "pandas",
        "arch",
        "rich",
        "tqdm",
        "yaml",
        "pydantic",
        "tensorboard",
    ),
    "ray": ("ray",),
    "envpool": ("envpool", "mujoco", "dm_control", "shimmy"),
    "sbx": ("sbx", "jax", "flax", "optax", "tensorflow_probability"),
}
"""The top-level modules that each extra of pyproject.toml installs itself."""

EXTRA_INCLUDES: dict[str, tuple[str, ...]] = {
    "envs": ("sb3",),
    "experiments": ("sb3", "figures"),
    "ray": ("experiments", "sb3", "figures"),
    "envpool": ("experiments", "sb3", "figures"),
    "sbx": ("sb3",),
}
"""The extras that an extra installs too (``perlin-rl[sb3]`` among its requirements)."""


class MissingExtraError(ImportError):
    """A part of perlin-rl was imported without the pip extra that installs its dependencies.

    :param part: what was imported, e.g. ``"perlin_rl.sb3"``
    :param extra: the extra that brings its dependencies, e.g. ``"sb3"``
    :param missing: the top-level modules that could not be imported
    :param only: a narrower ``pip install`` of just what is missing, offered after the extra
        (a suite's own dependencies, say)
    """

    def __init__(
        self, part: str, extra: str, missing: tuple[str, ...], only: str | None = None
    ) -> None:
        self.part = part
        self.extra = extra
        self.missing = missing
        narrower = f", or only what it needs: pip install {only}" if only else ""
        super().__init__(
            f"{part} needs {', '.join(missing)} (not installed): "
            f'pip install "perlin-rl[{extra}]"{narrower}',
            name=missing[0],
        )


def extra_modules(extra: str) -> tuple[str, ...]:
    """Return the top-level modules that `pip install "perlin-rl[extra]"` brings.

    :param extra: a key of :data:`EXTRA_MODULES`
    :return: its own modules, then those of the extras it includes
    """
    included = (EXTRA_MODULES[e] for e in EXTRA_INCLUDES.get(extra, ()))
    return EXTRA_MODULES[extra] + tuple(m for modules in included for m in modules)


def installed_version(distribution: str) -> str | None:
    """Return the installed version of a distribution (e.g. ``"dm-control"``), None if absent."""
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return None


def missing_modules(extra: str) -> tuple[str, ...]:
    """Return the modules an extra installs that are missing here (found without importing).

    :param extra: a key of :data:`EXTRA_MODULES`
    :return: the missing top-level modules of the extra and of those it includes
    """
    return tuple(m for m in extra_modules(extra) if importlib.util.find_spec(m) is None)


def require_extra(part: str, extra: str) -> None:
    """Raise :class:`MissingExtraError` if a module that `extra` installs is missing.

    :param part: what needs the extra, named in the error
    :param extra: a key of :data:`EXTRA_MODULES`
    :raises MissingExtraError: naming the missing modules and the extra to install
    """
    missing = missing_modules(extra)
    if missing:
        raise MissingExtraError(part, extra, missing)


@contextmanager
def extra_needed(part: str, extra: str) -> Iterator[None]:
    """Turn a failed import of one of an extra's modules into a :class:`MissingExtraError`.

    Any other import error passes unchanged, so a bug is not reported as a missing extra.

    :param part: what is being imported, named in the error
    :param extra: the key of :data:`EXTRA_MODULES` whose modules the imports need
    """
    try:
        yield
    except ModuleNotFoundError as error:
        root = (error.name or "").partition(".")[0]
        if root not in extra_modules(extra):
            raise
        raise MissingExtraError(part, extra, (root,)) from error
