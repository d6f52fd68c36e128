"""The `dmc` suite's tasks for a batch of envs at once, in envpool's C++ ports of dm_control.

Framework-free: the JAX trainer steps a pool from its compiled program
(`perlin_rl.jax.envs.host_env`). Observations are flattened as our gymnasium env of the id
flattens dm_control's (shimmy's dict, sorted by key, then `FlattenObservation`), and episode
ends follow gymnasium's semantics as SB3 sees them: at a terminal or truncated step the pool
returns the reset observation and the episode's final one apart.
"""

from __future__ import annotations

import numpy as np

from perlin_rl.extras import extra_needed

DMC_OBSERVATION_KEYS: dict[str, tuple[str, ...]] = {
    "acrobot-swingup": ("orientations", "velocity"),
    "ball_in_cup-catch": ("position", "velocity"),
    "cartpole-balance_sparse": ("position", "velocity"),
    "cartpole-swingup": ("position", "velocity"),
    "cartpole-swingup_sparse": ("position", "velocity"),
    "cheetah-run": ("position", "velocity"),
    "finger-spin": ("position", "touch", "velocity"),
    "finger-turn_hard": ("dist_to_target", "position", "target_position", "touch", "velocity"),
    "fish-swim": ("joint_angles", "target", "upright", "velocity"),
    "hopper-hop": ("position", "touch", "velocity"),
    "hopper-stand": ("position", "touch", "velocity"),
    "pendulum-swingup": ("orientation", "velocity"),
    "point_mass-easy": ("position", "velocity"),
    "reacher-easy": ("position", "to_target", "velocity"),
    "reacher-hard": ("position", "to_target", "velocity"),
    "walker-run": ("height", "orientations", "velocity"),
    "walker-walk": ("height", "orientations", "velocity"),
}
"""dm_control's observation keys of each task in the order our gymnasium env flattens them
(shimmy's dict space sorts them; envpool's FingerSpin also reports finger-turn's two target
entries, which dm_control's spin task does not observe: they are left out)."""

DM_CONTROL_TASKS: frozenset[str] = frozenset({"finger-spin", "finger-turn_hard"})
"""The tasks whose envpool port does not follow dm_control here, so the jax engine steps
dm_control itself (`perlin_rl.envs.dm_control_pool`): the finger's. envpool 1.2.5 links MuJoCo
3.6.0 and we pin 3.3.0, and the finger moves differently on them (same model file and task
code): under sine actions finger-spin returns 53.1 on envpool and 34.8 on dm_control (z = 8.9,
100 episodes each), and finger-turn_hard's spinner turns at half the mean speed on envpool
(z = 33 over 30 episodes, though its returns agree). On MuJoCo 3.6.0 and dm_control 1.0.38 both
agree with envpool; no other task differs (`perlin_rl.envs.dmc_law`, docs/figures/dmc_law)."""

DMC_EPISODE_STEPS = 1000
"""Every task of the suite runs 1000 control steps (dm_control's time limit over its control
timestep), without action repeat."""


def envpool_id(task: str) -> str:
    """Return envpool's id of a dm_control task: ``"cheetah-run"`` -> ``"CheetahRun-v1"``."""
    domain, name = task.split("-")
    words = domain.split("_") + name.split("_")
    return "".join(word.capitalize() for word in words) + "-v1"


def dmc_spaces(task: str) -> tuple[int, np.ndarray, np.ndarray]:
    """Return a task's flat observation size and its action box (low, high), from envpool's spec.

    :param task: a task of the `dmc` suite
    """
    check_dmc_task(task)
    with extra_needed("the jax engine's DMC tasks", "envpool"):
        import envpool

    spec = envpool.make_spec(envpool_id(task))
    shapes = spec.observation_space.spaces
    size = sum(int(np.prod(shapes[k].shape)) for k in DMC_OBSERVATION_KEYS[task])
    box = spec.action_space
    return size, np.asarray(box.low, np.float64), np.asarray(box.high, np.float64)


def check_dmc_task(task: str) -> None:
    """Refuse a task the `dmc` suite does not hold, naming it and the tasks it does.

    :raises ValueError: an unknown task
    """
    if task not in DMC_OBSERVATION_KEYS:
        raise ValueError(
            f"no host version of dmc task {task!r} for the jax engine; choose one of: "
            f"{', '.join(DMC_OBSERVATION_KEYS)}"
        )


class DmcPool:
    """`n` envs of one dm_control task stepped together, each with its own seed.

    :param task: a task of the `dmc` suite (a key of `DMC_OBSERVATION_KEYS`)
    :param seeds: each env's seed (its reset states are a function of it alone)
    :param threads: envpool's worker threads (0: one per core)
    :raises ValueError: a task the suite does not hold
    :raises ImportError: envpool is missing, naming the extra to install
    """

    def __init__(self, task: str, seeds: list[int], threads: int = 0) -> None:
        check_dmc_task(task)
        with extra_needed("the jax engine's DMC tasks", "envpool"):
            import envpool

        self.task = task
        self.keys = DMC_OBSERVATION_KEYS[task]
        self.n = len(seeds)
        self._pool = envpool.make(
            envpool_id(task),
            env_type="gymnasium",
            num_envs=self.n,
            seed=0,
            env_seed=[int(s) for s in seeds],
            num_threads=threads,
            max_episode_steps=DMC_EPISODE_STEPS,
        )

    def _flat(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        return np.concatenate([np.asarray(obs[k]).reshape(len(obs[k]), -1) for k in self.keys], 1)

    def reset(self) -> np.ndarray:
        """Start a new episode in every env; return the observations (n, obs_dim)."""
        obs, _ = self._pool.reset()
        return self._flat(obs)

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, ...]:
        """Step every env; envs whose episode ended start the next one at once.

        :param actions: (n, action_dim), within the action box
        :return: obs (the reset one where an episode ended), reward, terminated, truncated,
            and the final observation (the step's own observation everywhere)
        """
        obs, reward, terminated, truncated, _ = self._pool.step(np.asarray(actions, np.float64))
        final = self._flat(obs)
        done = np.flatnonzero(terminated | truncated)
        out = final.copy()
        if done.size:
            fresh, _ = self._pool.reset(done.astype(np.int32))
            out[done] = self._flat(fresh)
        return out, np.asarray(reward, np.float64), terminated, truncated, final

    def close(self) -> None:
        """End envpool's envs and their threads."""
        self._pool.close()
