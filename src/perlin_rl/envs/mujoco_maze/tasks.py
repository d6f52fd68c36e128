"""The tasks of mujoco-maze 0.2.0: structure, goals, reward and termination of each id.

Each upstream registry entry ``<Task>-v<k>`` becomes one :class:`TaskSpec`; the reward kinds
reproduce what upstream's classes *do*, which is not always what their names say (see
:data:`TASKS` and docs/envs.md, "What differs from upstream").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from perlin_rl.envs.mujoco_maze.structure import Structure, parse

RewardKind = Literal["sparse", "zero", "dense"]
AGENTS = ("Point", "Ant", "Swimmer")
"""The agents upstream registers mazes for (its Reacher is left out, see docs/envs.md)."""

RED = (0.7, 0.1, 0.1)
GREEN = (0.1, 0.7, 0.1)
PENALTY = -0.0001
"""The per-step reward of upstream's goal tasks away from every goal."""


@dataclass(frozen=True)
class Goal:
    """A goal: reached when the tracked position is within ``threshold`` of ``pos``.

    :param pos: the goal in units of the maze scale (2 numbers, or 3 with a height).
    :param reward_scale: the reward on reaching it (1 for a goal, 0.5 for a subgoal).
    :param threshold: the reach distance in world units (upstream's 0.6).
    :param rgb: the colour of its site.
    :param z: an absolute height (not scaled), making the goal 3-d (upstream's Fall: 4.5).
    """

    pos: tuple[float, float]
    reward_scale: float = 1.0
    threshold: float = 0.6
    rgb: tuple[float, float, float] = RED
    z: float | None = None

    def position(self, scale: float) -> np.ndarray:
        """Return the goal's world position: x, y times the scale, then z if it has one."""
        xy = [p * scale for p in self.pos]
        return np.asarray(xy if self.z is None else [*xy, self.z], dtype=np.float64)


@dataclass(frozen=True)
class TaskSpec:
    """One maze task as upstream's task class defines it.

    :param name: the upstream class name this spec reproduces (e.g. ``"GoalRewardUMaze"``).
    :param structure: the maze grid (see :mod:`.structure`).
    :param scaling: the cell size per agent ``(ant, point, swimmer)``; None: not registered.
    :param goals: the goals; the first is the primary goal (the dense reward's target).
    :param reward: ``"sparse"`` (the first reached goal's ``reward_scale``, else
        :data:`PENALTY`), ``"zero"`` (always 0) or ``"dense"`` (minus the distance to the first
        goal over the scale).
    :param track_ball: goals are reached by the object ball (Billiard), not the agent.
    :param observe_blocks: append the movable blocks' positions to the observation.
    :param observe_balls: append the object balls' positions to the observation.
    :param inner_reward_scaling: weight of the agent's own reward (Ant, Swimmer locomotion).
    """

    name: str
    structure: Structure
    scaling: tuple[float | None, float | None, float | None] = (8.0, 4.0, 4.0)
    goals: tuple[Goal, ...] = ()
    reward: RewardKind = "sparse"
    track_ball: bool = False
    observe_blocks: bool = False
    observe_balls: bool = False
    inner_reward_scaling: float = 0.01
    penalty: float = PENALTY

    def scale_for(self, agent: str) -> float | None:
        """Return the cell size for an agent, None if upstream registers no such env."""
        return self.scaling[("Ant", "Point", "Swimmer").index(agent)]

    def goal_positions(self, scale: float) -> list[np.ndarray]:
        """Return each goal's world position (the units times the scale)."""
        return [g.position(scale) for g in self.goals]

    def tracked(self, obs: np.ndarray) -> np.ndarray:
        """Return the part of an observation the goals are measured on (agent or ball)."""
        return obs[3:6] if self.track_ball else obs

    def reached(self, obs: np.ndarray, goals: list[np.ndarray]) -> list[bool]:
        """Whether each goal is reached in an observation.

        :param obs: the observation.
        :param goals: :meth:`goal_positions` (precomputed by the env).
        """
        pos = self.tracked(obs)
        hits = []
        for g, p in zip(self.goals, goals, strict=True):
            d = pos[: p.shape[0]] - p
            hits.append(math.sqrt(d @ d) <= g.threshold)  # = np.linalg.norm, faster
        return hits

    def outer_reward(
        self, obs: np.ndarray, scale: float, goals: list[np.ndarray], reached: list[bool]
    ) -> float:
        """Return the task's reward for an observation, as upstream's ``reward``.

        :param obs: the observation.
        :param scale: the cell size.
        :param goals: :meth:`goal_positions`.
        :param reached: :meth:`reached` of the observation.
        """
        if self.reward == "zero":
            return 0.0
        if self.reward == "dense":
            pos = self.tracked(obs)
            return float(-(np.sum(np.square(pos[: goals[0].shape[0]] - goals[0])) ** 0.5) / scale)
        for goal, hit in zip(self.goals, reached, strict=True):
            if hit:
                return goal.reward_scale
        return self.penalty


def _sub(*pos: tuple[float, float]) -> tuple[Goal, ...]:
    return tuple(Goal(p, reward_scale=0.5, rgb=GREEN) for p in pos)


_UMAZE = parse(["BBBBB", "BR..B", "BBB.B", "B...B", "BBBBB"])
_SIMPLE_ROOM = parse(["BBBBB", "BR..B", "BBBBB"])
_SQUARE_ROOM = parse(["BBBBB", "B...B", "B.R.B", "B...B", "BBBBB"])
_PUSH = parse(["BBBBB", "B.RBB", "B.M.B", "BB.BB", "BBBBB"])
_FALL = parse(["BBBB", "BR.B", "B.YB", "BCCB", "B..B", "BBBB"])
_2ROOMS = parse(
    ["BBBBBBBB", "B...B..B", "B...B..B", "B.R.B..B", "B...B..B", "B......B", "BBBBBBBB"]
)
_4ROOMS = parse(
    [
        "BBBBBBBBB",
        "B...B...B",
        "B.......B",
        "B...B...B",
        "BB.BBB.BB",
        "B...B...B",
        "B.......B",
        "BR..B...B",
        "BBBBBBBBB",
    ]
)
_TROOM = parse(["BBBBBBB", "B..B..B", "B..B..B", "B.BBB.B", "B..R..B", "BBBBBBB"])
_CORRIDOR = parse(
    [
        "BBBBBBBBB",
        "B..B....B",
        "B..B....B",
        "B.....BBB",
        "B...R...B",
        "BBB.....B",
        "B....B..B",
        "B....B..B",
        "BBBBBBBBB",
    ]
)
_BLOCK_MAZE = parse(["BBBBB", "BR..B", "BBBMB", "B...B", "B...B", "BBBBB"])
_BILLIARD = parse(["BBBBBBB", "B.....B", "B.....B", "B..O..B", "B..R..B", "B.....B", "BBBBBBB"])
_BANDIT = parse(["BBBBBBB", "B..BB.B", "B.....B", "BRO.BBB", "B.....B", "B.....B", "BBBBBBB"])

_ROOMS = (4.0, 4.0, 4.0)
_UMAZE_GOAL = TaskSpec("GoalRewardUMaze", _UMAZE, goals=(Goal((0.0, 2.0)),))
_SIMPLE_GOAL = TaskSpec("GoalRewardSimpleRoom", _SIMPLE_ROOM, goals=(Goal((2.0, 0.0)),))
_SQUARE_GOAL = TaskSpec(
    "GoalRewardSquareRoom", _SQUARE_ROOM, scaling=(4.0, 4.0, 2.0), goals=(Goal((1.0, 0.0)),)
)
_PUSH_GOAL = TaskSpec("GoalRewardPush", _PUSH, goals=(Goal((0.0, 2.375)),), observe_blocks=True)
_FALL_GOAL = TaskSpec(
    "GoalRewardFall", _FALL, goals=(Goal((0.0, 3.375), z=4.5),), observe_blocks=True
)
_2ROOMS_GOAL = TaskSpec("GoalReward2Rooms", _2ROOMS, scaling=_ROOMS, goals=(Goal((4.0, -2.0)),))
_4ROOMS_GOAL = TaskSpec("GoalReward4Rooms", _4ROOMS, scaling=_ROOMS, goals=(Goal((6.0, -6.0)),))
_TROOM_GOAL = TaskSpec("GoalRewardTRoom", _TROOM, scaling=_ROOMS, goals=(Goal((2.0, -3.0)),))
_CORRIDOR_GOAL = TaskSpec(
    "GoalRewardCorridor", _CORRIDOR, scaling=(4.0, 4.0, 1.0), goals=(Goal((3.0, -3.0)),)
)
_BLOCK_GOAL = TaskSpec(
    "GoalRewardBlockMaze",
    _BLOCK_MAZE,
    scaling=(8.0, 4.0, None),
    goals=(Goal((0.0, 3.0)),),
    observe_blocks=True,
)
_BALL_THRESHOLD = 1.3  # the object ball's size 1 plus upstream's GOAL_SIZE 0.3
_BILLIARD_GOAL = TaskSpec(
    "GoalRewardBilliard",
    _BILLIARD,
    scaling=(None, 3.0, None),
    goals=(Goal((2.0, -3.0), threshold=_BALL_THRESHOLD),),
    track_ball=True,
    observe_balls=True,
)


def _dist_quirk(goal_task: TaskSpec) -> TaskSpec:
    """Return upstream's ``DistReward<Task>``, which behaves as its goal task.

    ``DistReward<Task>(GoalReward<Task>, DistRewardMixIn)`` puts the goal class first in the
    method order, so its sparse reward wins over the mix-in's distance reward.
    """
    return replace(goal_task, name=goal_task.name.replace("GoalReward", "DistReward"))


def _ball_goals(*pos: tuple[float, float], reward_scale: float) -> tuple[Goal, ...]:
    rgb = RED if reward_scale == 1.0 else GREEN
    return tuple(Goal(p, reward_scale, _BALL_THRESHOLD, rgb) for p in pos)


TASKS: dict[str, tuple[TaskSpec, ...]] = {
    "SimpleRoom": (_dist_quirk(_SIMPLE_GOAL), _SIMPLE_GOAL),
    "SquareRoom": (
        _dist_quirk(_SQUARE_GOAL),
        _SQUARE_GOAL,
        # NoRewardSquareRoom subclasses GoalRewardSimpleRoom: SimpleRoom's maze, goal, scaling.
        replace(_SIMPLE_GOAL, name="NoRewardSquareRoom", reward="zero"),
    ),
    "UMaze": (_dist_quirk(_UMAZE_GOAL), _UMAZE_GOAL),
    "Push": (_dist_quirk(_PUSH_GOAL), _PUSH_GOAL),
    "Fall": (_dist_quirk(_FALL_GOAL), _FALL_GOAL),
    "2Rooms": (
        _dist_quirk(_2ROOMS_GOAL),
        _2ROOMS_GOAL,
        replace(
            _2ROOMS_GOAL,
            name="SubGoal2Rooms",
            goals=_2ROOMS_GOAL.goals + _sub((1.0, -2.0), (-1.0, 2.0)),
        ),
    ),
    "4Rooms": (
        _dist_quirk(_4ROOMS_GOAL),
        _4ROOMS_GOAL,
        replace(
            _4ROOMS_GOAL,
            name="SubGoal4Rooms",
            goals=_4ROOMS_GOAL.goals + _sub((0.0, -6.0), (6.0, 0.0)),
        ),
    ),
    "TRoom": (
        _dist_quirk(_TROOM_GOAL),
        _TROOM_GOAL,
        replace(_TROOM_GOAL, name="SubGoalTRoom", goals=_TROOM_GOAL.goals + _sub((-2.0, -3.0))),
    ),
    "BlockMaze": (_dist_quirk(_BLOCK_GOAL), _BLOCK_GOAL),
    "Corridor": (
        _dist_quirk(_CORRIDOR_GOAL),
        _CORRIDOR_GOAL,
        replace(_CORRIDOR_GOAL, name="NoRewardCorridor", goals=(), reward="zero"),
    ),
    "Billiard": (
        # DistRewardBilliard overrides reward itself: the one real dense reward upstream has.
        replace(_BILLIARD_GOAL, name="DistRewardBilliard", reward="dense"),
        _BILLIARD_GOAL,
        replace(
            _BILLIARD_GOAL,
            name="SubGoalBilliard",
            goals=_BILLIARD_GOAL.goals
            + _ball_goals((-2.0, -3.0), (-2.0, 1.0), (2.0, 1.0), reward_scale=0.5),
        ),
        replace(
            _BILLIARD_GOAL,
            name="BanditBilliard",
            structure=_BANDIT,
            goals=_ball_goals((4.0, -2.0), reward_scale=1.0)
            + _ball_goals((4.0, 2.0), reward_scale=0.5),
        ),
        replace(_BILLIARD_GOAL, name="NoRewardBilliard", goals=(), reward="zero"),
    ),
}
"""Every task upstream 0.2.0 registers, its variants in registry order (index = id version)."""

DENSE_TASKS = tuple(t for t in TASKS if t != "Billiard")
"""Tasks with a ``<Task>Dense`` variant: the distance reward upstream's v0 names but drops."""


def dense_variant(task: str) -> TaskSpec:
    """Return the real dense variant of a task: its goal task with the distance reward.

    :param task: one of :data:`DENSE_TASKS`.
    """
    if task not in DENSE_TASKS:
        raise ValueError(
            f"no dense variant of task '{task}'; choose one of: {', '.join(DENSE_TASKS)}"
        )
    goal_task = TASKS[task][1]
    return replace(goal_task, name=f"DenseReward{task}", reward="dense")


def task_spec(task: str, version: int) -> TaskSpec:
    """Return the spec of upstream's ``<Task>-v<version>``.

    :param task: a key of :data:`TASKS`.
    :param version: the index into the task's variants.
    :raises ValueError: an unknown task or version, naming the allowed ones.
    """
    if task not in TASKS:
        raise ValueError(f"unknown maze task '{task}'; choose one of: {', '.join(TASKS)}")
    variants = TASKS[task]
    if not isinstance(version, int) or not 0 <= version < len(variants):
        allowed = ", ".join(f"{v} ({s.name})" for v, s in enumerate(variants))
        raise ValueError(
            f"unknown reward version {version!r} of '{task}'; choose one of: {allowed}"
        )
    return variants[version]
