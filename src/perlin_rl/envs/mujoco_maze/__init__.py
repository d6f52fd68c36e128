"""mujoco-maze 0.2.0 (Kanagawa) ported to gymnasium and ``mujoco`` 3, and the custom mazes v1.

Modules: :mod:`.structure` (grids), :mod:`.tasks` (upstream's tasks), :mod:`.collision` and
:mod:`.point` (the Point's pure-numpy step), :mod:`.agents` and :mod:`.builder` (MJCF),
:mod:`.env` (the gymnasium env), :mod:`.render`, :mod:`.corners` (custom mazes v1),
:mod:`.registration` (ids). Importing this package loads no MuJoCo. See docs/envs.md.
"""

from perlin_rl.envs.mujoco_maze.registration import MUJOCO_MAZE_IDS, register_mujoco_maze
from perlin_rl.envs.mujoco_maze.tasks import AGENTS, TASKS, TaskSpec, task_spec

__all__ = ["AGENTS", "MUJOCO_MAZE_IDS", "TASKS", "TaskSpec", "register_mujoco_maze", "task_spec"]
