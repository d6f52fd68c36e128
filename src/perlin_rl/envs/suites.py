"""The paper's benchmark suites: which env ids each holds, its preset table and its dependency.

An env id is ``"<suite>/<task>"`` (``"dmc/cartpole-swingup_sparse"``); plain gymnasium ids work too.
"""

from __future__ import annotations

import difflib
import importlib.util
from collections.abc import Iterable
from dataclasses import dataclass, field

from perlin_rl.envs.mujoco_maze.registration import MUJOCO_MAZE_IDS
from perlin_rl.extras import MissingExtraError
from perlin_rl.metrics.smoothness import ActionKind

BASE = "base"
"""Suite name given to a plain gymnasium id that belongs to no suite: the base table applies."""


@dataclass(frozen=True)
class Suite:
    """One benchmark suite of the paper (section 4, appendix C).

    :param name: the suite's name, the prefix of its env ids.
    :param tasks: the task names; the env ids are ``f"{name}/{task}"``.
    :param table: which of appendix C's tables applies: ``"base"``, ``"pybullet"`` or
        ``"metaworld"``.
    :param actions_are: what the actions set, for the mean squared jerk (appendix B.1): forces
        and torques are ``"acceleration"``, position increments are ``"velocity"``.
    :param velocity_tasks: the tasks whose actions are velocities in a suite of
        ``"acceleration"`` (MujocoMaze's Point beside its Ant, the v1 mazes beside v0).
    :param modules: the modules the suite imports; a missing one is reported with ``pip``.
    :param pip: the ``pip install`` arguments that bring the modules in.
    """

    name: str
    tasks: tuple[str, ...]
    table: str
    actions_are: ActionKind
    modules: tuple[str, ...]
    pip: str
    velocity_tasks: tuple[str, ...] = field(default=())

    def task_actions(self, task: str) -> ActionKind:
        """Return what a task's actions set (see ``actions_are`` and ``velocity_tasks``)."""
        return "velocity" if task in self.velocity_tasks else self.actions_are

    @property
    def env_ids(self) -> list[str]:
        """The env ids of the suite, ``"<suite>/<task>"``."""
        return [f"{self.name}/{task}" for task in self.tasks]

    def gym_id(self, task: str) -> str:
        """Return the gymnasium id behind a task (pybullet and metaworld tasks: the task)."""
        if self.name == "mazes":
            return f"PerlinRL/{task}"
        if self.name == "mujocomaze":
            return f"MujocoMaze/{task}"
        if self.name == "dmc":
            return f"dm_control/{task}-v0"
        return task

    def check_installed(self) -> None:
        """Raise MissingExtraError (an ImportError) naming the ``envs`` extra and ``pip``."""
        missing = tuple(m for m in self.modules if importlib.util.find_spec(m) is None)
        if missing:
            raise MissingExtraError(f"suite '{self.name}'", "envs", missing, only=self.pip)


# The colored-noise-in-PPO study's DeepMind Control tasks (Hollenstein et al., 2024), which the
# paper's DMC suite follows (section 4.4): sparse and dense, balance and locomotion.
_DMC_TASKS = (
    "cartpole-swingup_sparse",
    "acrobot-swingup",
    "ball_in_cup-catch",
    "cartpole-balance_sparse",
    "cartpole-swingup",
    "cheetah-run",
    "finger-spin",
    "finger-turn_hard",
    "fish-swim",
    "hopper-hop",
    "hopper-stand",
    "pendulum-swingup",
    "point_mass-easy",
    "reacher-easy",
    "reacher-hard",
    "walker-run",
    "walker-walk",
)

# The paper's MujocoMaze: our port of mujoco-maze 0.2.0, every id upstream registers for its
# Point and Ant agents (perlin_rl.envs.mujoco_maze).
_MUJOCO_MAZE_TASKS = tuple(
    i.removeprefix("MujocoMaze/")
    for i, kw in MUJOCO_MAZE_IDS.items()
    if kw["agent"] in ("Point", "Ant") and not kw.get("dense")
)

# gymnasium-robotics' PointMaze and AntMaze (D4RL's maps), sparse and dense: the stand-in for
# MujocoMaze before the port, kept as a suite of its own.
_MAZE_MAPS = ("UMaze", "UMazeDense", "Medium", "MediumDense", "Large", "LargeDense")

_METAWORLD_TASKS = (
    "assembly-v3",
    "basketball-v3",
    "bin-picking-v3",
    "box-close-v3",
    "button-press-topdown-v3",
    "button-press-topdown-wall-v3",
    "button-press-v3",
    "button-press-wall-v3",
    "coffee-button-v3",
    "coffee-pull-v3",
    "coffee-push-v3",
    "dial-turn-v3",
    "disassemble-v3",
    "door-close-v3",
    "door-lock-v3",
    "door-open-v3",
    "door-unlock-v3",
    "drawer-close-v3",
    "drawer-open-v3",
    "faucet-close-v3",
    "faucet-open-v3",
    "hammer-v3",
    "hand-insert-v3",
    "handle-press-side-v3",
    "handle-press-v3",
    "handle-pull-side-v3",
    "handle-pull-v3",
    "lever-pull-v3",
    "peg-insert-side-v3",
    "peg-unplug-side-v3",
    "pick-out-of-hole-v3",
    "pick-place-v3",
    "pick-place-wall-v3",
    "plate-slide-back-side-v3",
    "plate-slide-back-v3",
    "plate-slide-side-v3",
    "plate-slide-v3",
    "push-back-v3",
    "push-v3",
    "push-wall-v3",
    "reach-v3",
    "reach-wall-v3",
    "shelf-place-v3",
    "soccer-v3",
    "stick-pull-v3",
    "stick-push-v3",
    "sweep-into-v3",
    "sweep-v3",
    "window-close-v3",
    "window-open-v3",
)

_SUITE_LIST = (
    Suite(
        "mountaincar",
        ("MountainCarContinuous-v0",),
        "base",
        "acceleration",
        ("gymnasium",),
        "gymnasium",
    ),
    # v0: gymnasium-robotics' force-driven ball; v1: MujocoMaze's kinematic Point.
    Suite(
        "mazes",
        ("MazeStatic-v0", "MazeRandomGoal-v0", "MazeStatic-v1", "MazeRandomGoal-v1"),
        "base",
        "acceleration",
        ("gymnasium_robotics", "mujoco"),
        "gymnasium-robotics==1.4.2 mujoco==3.3.0",
        velocity_tasks=("MazeStatic-v1", "MazeRandomGoal-v1"),
    ),
    Suite(
        "mujocomaze",
        _MUJOCO_MAZE_TASKS,
        "base",
        "acceleration",
        ("mujoco",),
        "mujoco==3.3.0",
        velocity_tasks=tuple(t for t in _MUJOCO_MAZE_TASKS if t.startswith("Point")),
    ),
    Suite(
        "d4rlmaze",
        tuple(f"PointMaze_{m}-v3" for m in _MAZE_MAPS)
        + tuple(f"AntMaze_{m}-v5" for m in _MAZE_MAPS),
        "base",
        "acceleration",
        ("gymnasium_robotics", "mujoco"),
        "gymnasium-robotics==1.4.2 mujoco==3.3.0",
    ),
    Suite(
        "dmc",
        _DMC_TASKS,
        "base",
        "acceleration",
        ("shimmy", "dm_control"),
        "'shimmy[dm-control]==2.1.0' dm-control==1.0.28",
    ),
    Suite(
        "pybullet",
        (
            "HalfCheetahBulletEnv-v0",
            "AntBulletEnv-v0",
            "HopperBulletEnv-v0",
            "Walker2DBulletEnv-v0",
        ),
        "pybullet",
        "acceleration",
        ("pybullet", "pybullet_envs", "gym"),
        "pybullet==3.2.7 gym==0.26.2 'setuptools<81'",
    ),
    # Meta-World's actions move the end effector's mocap by a position increment per step:
    # velocities, so the jerk takes two finite differences (appendix B.1).
    Suite(
        "metaworld",
        _METAWORLD_TASKS,
        "metaworld",
        "velocity",
        ("metaworld",),
        "metaworld==3.1.1",
    ),
)

SUITE_SPECS: dict[str, Suite] = {s.name: s for s in _SUITE_LIST}
"""Every suite by name."""

SUITES: dict[str, list[str]] = {s.name: s.env_ids for s in _SUITE_LIST}
"""Every suite's env ids by suite name."""

# The gymnasium ids that stand for a suite's task, so "MountainCarContinuous-v0" or
# "dm_control/cheetah-run-v0" get their suite's preset too.
_BY_GYM_ID: dict[str, tuple[Suite, str]] = {
    s.gym_id(t): (s, t)
    for s in _SUITE_LIST
    if s.name not in ("pybullet", "metaworld")
    for t in s.tasks
}

# Our own gymnasium ids outside every suite whose actions are velocities (the rest, e.g. the
# Swimmer mazes, act through torques).
_OWN_ACTIONS: dict[str, ActionKind] = {
    "PerlinRL/ExplorationBox-v0": "velocity",
    **{i: "velocity" for i, kw in MUJOCO_MAZE_IDS.items() if kw["agent"] == "Point"},
}


def did_you_mean(env_id: str, known: Iterable[str]) -> str:
    """Return `` (did you mean A, B?)`` naming the known ids nearest to a misspelt one, or "".

    :param env_id: the unknown id
    :param known: the ids it may have meant
    """
    close = difflib.get_close_matches(env_id, list(known), n=3, cutoff=0.8)
    return f" (did you mean {', '.join(close)}?)" if close else ""


def resolve(env_id: str) -> tuple[Suite | None, str]:
    """Split an env id into its suite and task; a plain gymnasium id outside suites: (None, id).

    :param env_id: ``"<suite>/<task>"`` or any gymnasium id.
    :return: the suite (None for a plain gymnasium id of no suite) and the task or gymnasium id.
    :raises ValueError: a suite prefix with a task the suite does not hold.
    """
    prefix, _, task = env_id.partition("/")
    if prefix in SUITE_SPECS:
        suite = SUITE_SPECS[prefix]
        if task not in suite.tasks:
            raise ValueError(
                f"unknown env '{env_id}'{did_you_mean(env_id, suite.env_ids)}; suite "
                f"'{prefix}' holds: {', '.join(suite.env_ids)}"
            )
        return suite, task
    if env_id in _BY_GYM_ID:
        return _BY_GYM_ID[env_id]
    return None, env_id


def suite_of(env_id: str) -> str:
    """Return the suite whose preset applies to an env id; ``"base"`` for one of no suite.

    :param env_id: ``"<suite>/<task>"``, or a gymnasium id (a suite's own gymnasium id such as
        ``"MountainCarContinuous-v0"`` gives that suite).
    """
    suite, _ = resolve(env_id)
    return BASE if suite is None else suite.name


def actions_are(env_id: str) -> ActionKind:
    """Return whether an env's actions are velocities or accelerations (forces, torques).

    Gymnasium ids of no suite default to ``"acceleration"``: classic control and MuJoCo act
    through forces and torques.

    :param env_id: an env id as :func:`suite_of` takes.
    """
    suite, task = resolve(env_id)
    if suite is None:
        return _OWN_ACTIONS.get(task, "acceleration")
    return suite.task_actions(task)


def get_suite(name: str) -> Suite:
    """Return the suite of a name.

    :param name: a suite name of :data:`SUITES`.
    :raises ValueError: an unknown suite name, listing the known ones.
    """
    if name not in SUITE_SPECS:
        raise ValueError(f"unknown suite '{name}'; choose one of: {', '.join(SUITE_SPECS)}")
    return SUITE_SPECS[name]
