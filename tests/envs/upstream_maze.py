"""Test-side adapter: upstream mujoco-maze 0.2.0's own MazeEnv, driven on ``mujoco`` 3.

Upstream needs mujoco-py (retired) for its agents' simulator; everything else (MazeEnv's XML
building, step, collision, tasks) is its own code, run unchanged. The adapter emulates:
- the package import without its ``__init__`` (which registers gym ids and imports all agents);
- mujoco-py's ``sim`` (``sim.data``, ``sim.model.nq``, ``sim.step`` = ``mj_step``) and
  ``model.body_name2id``, over a ``mujoco.MjModel`` compiled from upstream's generated XML,
  into which ``autolimits="false"`` is inserted (MuJoCo 2's reading of joint limits, without
  which MuJoCo 3 rejects the object-ball joints), the Swimmer's removed
  ``collision="predefined"`` is replaced by ``<flag contact="disable"/>`` and the typo of its
  light's ``pos="0 0s 1.3"`` (MuJoCo 3 refuses it; lights do not act on the physics) is fixed;
- gym's old ``MujocoEnv`` helpers the agents call: ``set_state`` (set, then ``mj_forward``),
  ``do_simulation`` (``ctrl``, then ``frame_skip`` steps), ``dt``, ``get_body_com`` (``xpos``),
  ``init_qpos``/``init_qvel``, ``reset`` and the observation space.
"""

from __future__ import annotations

import importlib
import importlib.util
import re
import sys
import types
from pathlib import Path

import gymnasium
import mujoco
import numpy as np


def _load_upstream() -> types.SimpleNamespace:
    spec = importlib.util.find_spec("mujoco_maze")
    if spec is None or spec.submodule_search_locations is None:
        raise ImportError("mujoco-maze==0.2.0 is missing: pip install --no-deps mujoco-maze==0.2.0")
    root = Path(next(iter(spec.submodule_search_locations)))
    if "mujoco_maze" not in sys.modules:
        package = types.ModuleType("mujoco_maze")
        package.__path__ = [str(root)]
        sys.modules["mujoco_maze"] = package
    mods = {
        name: importlib.import_module(f"mujoco_maze.{name}")
        for name in ("maze_env_utils", "maze_task", "point", "ant", "swimmer", "maze_env")
    }
    return types.SimpleNamespace(**mods)


UPSTREAM = _load_upstream()


class _ModelShim:
    def __init__(self, model: mujoco.MjModel) -> None:
        self.raw = model
        self.nq, self.nv = model.nq, model.nv

    def body_name2id(self, name: str) -> int:
        return self.raw.body(name).id


class _SimShim:
    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = _ModelShim(model)
        self.data = mujoco.MjData(model)

    def step(self) -> None:
        mujoco.mj_step(self.model.raw, self.data)


def _compile(file_path: str) -> mujoco.MjModel:
    xml = Path(file_path).read_text()
    xml = re.sub(r"<compiler ", '<compiler autolimits="false" ', xml, count=1)
    if 'collision="predefined"' in xml:
        xml = xml.replace('collision="predefined" ', "")
        xml = re.sub(r"(<option [^>]*?)\s*/>", r'\1><flag contact="disable" /></option>', xml)
    xml = xml.replace('pos="0 0s 1.3"', 'pos="0 0 1.3"')
    return mujoco.MjModel.from_xml_string(xml)


def _adapted(agent_cls: type) -> type:
    class Adapted(agent_cls):
        def __init__(self, file_path: str, **kwargs: object) -> None:
            for key, value in kwargs.items():
                setattr(self, f"_{key}", value)
            if agent_cls is UPSTREAM.ant.AntEnv or agent_cls is UPSTREAM.swimmer.SwimmerEnv:
                self._forward_reward_weight = 1.0
                self._ctrl_cost_weight = 1e-4
                self._forward_reward_fn = UPSTREAM.ant.forward_reward_vnorm
            self.frame_skip = {"PointEnv": 1, "AntEnv": 5, "SwimmerEnv": 4}[agent_cls.__name__]
            self.sim = _SimShim(_compile(file_path))
            self.model, self.data = self.sim.model, self.sim.data
            self.init_qpos = self.data.qpos.ravel().copy()
            self.init_qvel = self.data.qvel.ravel().copy()
            self.np_random = np.random.RandomState(0)
            n = self._get_obs().shape[0]
            high = np.inf * np.ones(n, dtype=np.float32)
            if agent_cls is UPSTREAM.point.PointEnv:
                high[3:] = self.VELOCITY_LIMITS * 1.2
                high[self.ORI_IND] = np.pi
            self.observation_space = gymnasium.spaces.Box(-high, high)
            low, high_a = self.sim.model.raw.actuator_ctrlrange.T
            self.action_space = gymnasium.spaces.Box(
                low.astype(np.float32), high_a.astype(np.float32)
            )
            self.viewer = None

        @property
        def dt(self) -> float:
            return self.sim.model.raw.opt.timestep * self.frame_skip

        def set_state(self, qpos: np.ndarray, qvel: np.ndarray) -> None:
            self.data.qpos[:] = qpos
            self.data.qvel[:] = qvel
            mujoco.mj_forward(self.sim.model.raw, self.data)

        def do_simulation(self, ctrl: np.ndarray, n_frames: int) -> None:
            self.data.ctrl[:] = ctrl
            for _ in range(n_frames):
                self.sim.step()

        def get_body_com(self, name: str) -> np.ndarray:
            return self.data.body(name).xpos.copy()

        def reset(self) -> np.ndarray:
            mujoco.mj_resetData(self.sim.model.raw, self.data)
            return self.reset_model()

    Adapted.__name__ = f"Adapted{agent_cls.__name__}"
    return Adapted


AGENT_CLASSES = {
    "Point": _adapted(UPSTREAM.point.PointEnv),
    "Ant": _adapted(UPSTREAM.ant.AntEnv),
    "Swimmer": _adapted(UPSTREAM.swimmer.SwimmerEnv),
}
_SCALE_FIELD = {"Point": "point", "Ant": "ant", "Swimmer": "swimmer"}


def upstream_env(agent: str, task: str, version: int) -> object:
    """Upstream's ``MazeEnv`` of ``<agent><task>-v<version>``, as its gym registration builds it."""
    task_cls = UPSTREAM.maze_task.TaskRegistry.tasks(task)[version]
    return UPSTREAM.maze_env.MazeEnv(
        model_cls=AGENT_CLASSES[agent],
        maze_task=task_cls,
        maze_size_scaling=getattr(task_cls.MAZE_SIZE_SCALING, _SCALE_FIELD[agent]),
        inner_reward_scaling=task_cls.INNER_REWARD_SCALING,
    )


def upstream_ids(agent: str) -> list[tuple[str, int]]:
    """Every ``(task, version)`` upstream registers for an agent."""
    registry = UPSTREAM.maze_task.TaskRegistry
    return [
        (task, v)
        for task in registry.REGISTRY
        for v, cls in enumerate(registry.tasks(task))
        if getattr(cls.MAZE_SIZE_SCALING, _SCALE_FIELD[agent]) is not None
    ]
