"""The paper's environments and benchmark suites, by name, with their PPO presets.

Importing registers ``PerlinRL/ExplorationBox-v0``, ``PerlinRL/MazeStatic-v{0,1}``,
``PerlinRL/MazeRandomGoal-v{0,1}`` and the MujocoMaze port's ``MujocoMaze/*`` with gymnasium.
Env ids are ``"<suite>/<task>"``, e.g. ``"dmc/cartpole-swingup_sparse"``; ``make_env`` also
takes any gymnasium id. See docs/envs.md. It needs the `sb3` extra; the suites but
MountainCar need `pip install "perlin-rl[envs]"`.
"""

from typing import Any

from perlin_rl.extras import extra_needed
from perlin_rl.silencers import import_gym_quietly

import_gym_quietly()
with extra_needed("perlin_rl.envs", "sb3"):
    from perlin_rl.envs.presets import (
        PAPER_NOISES,
        TABLES,
        MetaWorldClipSchedule,
        PresetTable,
        noise_kwargs,
        normalization,
        preset,
        table,
    )
    from perlin_rl.envs.registration import REGISTERED_IDS, register_envs
    from perlin_rl.envs.suites import SUITE_SPECS, SUITES, Suite, actions_are, get_suite, suite_of

register_envs()

# The factory builds SB3 VecEnvs; imported on first use, so the presets and the suites (which
# the JAX trainer reads) come without SB3 and torch.
_FACTORY = ("make_env", "make_single_env")


def __getattr__(name: str) -> Any:
    if name in _FACTORY:
        with extra_needed("perlin_rl.envs", "sb3"):
            from perlin_rl.envs import factory

        return getattr(factory, name)
    raise AttributeError(f"module 'perlin_rl.envs' has no attribute {name!r}")


__all__ = [
    "PAPER_NOISES",
    "REGISTERED_IDS",
    "SUITES",
    "SUITE_SPECS",
    "TABLES",
    "MetaWorldClipSchedule",
    "PresetTable",
    "Suite",
    "actions_are",
    "get_suite",
    "make_env",
    "make_single_env",
    "noise_kwargs",
    "normalization",
    "preset",
    "suite_of",
    "table",
]
