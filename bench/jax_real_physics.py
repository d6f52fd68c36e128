"""Benchmark of the jax engine on real physics (DMC on envpool, the MuJoCo maze) against SB3.

Side by side in one process, per task: SB3's PPO with Perlin noise through ``make_model`` (one
torch thread; its aggregate over the machine's cores is at best cores x its CPU-time rate),
``perlin_rl.jax.ppo.train_many`` with 20 seeds vmapped (the suite's preset, ``samples:
per_env``: 4 envs x 2048 steps per rollout; compile time apart; one evaluation at the start and
one at the end, 1 + 1 episodes per seed), and the env alone: the same batched simulator (80
envs: 20 seeds x 4) stepped with random actions, no policy and no learning, the physics limit.
Tasks: the issue's four by default, or any with a jax version (e.g. ``mujocomaze/AntUMaze-v0``).
Run: ``.venv/bin/python bench/jax_real_physics.py [--tasks dmc/cheetah-run,...] [--rollouts 2]
[--xla-devices 1]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np
import stable_baselines3
import torch as th
from stable_baselines3.common.logger import Logger

from machine_info import cpu_name
from perlin_rl.envs import make_env, preset
from perlin_rl.envs.presets import noise_kwargs
from perlin_rl.sb3 import make_model

TASKS = ("dmc/cheetah-run", "dmc/walker-walk", "dmc/cartpole-swingup", "mazes/MazeStatic-v1")
ROLLOUT = 4 * 2048  # table 1's rollout under the "per_env" reading
SEEDS = 20


def sb3_rate(task: str, rollouts: int) -> float:
    """Return SB3's PPO training steps per CPU second on `task` (preset, per_env reading)."""
    env = make_env(task, n_envs=4, seed=0)
    kwargs = preset(task.split("/")[0], samples="per_env")
    model = make_model(
        "PPO", env, noise="perlin", noise_kwargs=noise_kwargs("base"), seed=0, **kwargs
    )
    model.set_logger(Logger(folder=None, output_formats=[]))
    cpu = time.process_time()
    model.learn(rollouts * ROLLOUT)
    cpu = time.process_time() - cpu
    env.close()
    return rollouts * ROLLOUT / cpu


def env_rate(task: str, steps: int = 300) -> float:
    """Return the batched simulator's env steps per second alone (80 envs, random actions)."""
    rng = np.random.default_rng(0)
    n = SEEDS * 4
    if task.startswith("dmc/"):
        from perlin_rl.envs.dmc_pool import DmcPool, dmc_spaces

        _, low, high = dmc_spaces(task.removeprefix("dmc/"))
        pool = DmcPool(task.removeprefix("dmc/"), list(range(n)))
        pool.reset()
        start = time.perf_counter()
        for _ in range(steps):
            pool.step(rng.uniform(low, high, (n, len(low))))
        return n * steps / (time.perf_counter() - start)
    from perlin_rl.envs.host_workers import HostWorkers

    workers = os.cpu_count() or 1
    if task.startswith("mazes/"):  # the v1 mazes: the Point's step over all envs at once
        batch = HostWorkers("perlin_rl.envs.mujoco_maze.batch:PointBatch", workers)
        qpos = rng.uniform(-0.1, 0.1, (n, 3))
        qvel, warm, settle = rng.normal(0, 0.1, (n, 3)), np.zeros((n, 3)), np.ones(n, bool)
        batch(qpos, qvel, warm, settle, np.zeros((n, 2)))
        low, high = np.array([-1.0, -0.25]), np.array([1.0, 0.25])
        start = time.perf_counter()
        for _ in range(steps):
            action = rng.uniform(low, high, (n, 2))
            qpos, qvel, warm = batch(qpos, qvel, warm, np.zeros(n, bool), action)
    else:  # the MujocoMaze port's ids: the gymnasium env's own step per env
        from perlin_rl.envs.mujoco_maze.batch import MazeEnvBatch
        from perlin_rl.jax.envs.registry import jax_gym_id

        gym_id = jax_gym_id(task)
        probe = MazeEnvBatch(gym_id)
        batch = HostWorkers("perlin_rl.envs.mujoco_maze.batch:MazeEnvBatch", workers, env_id=gym_id)
        qpos, qvel = (np.tile(x, (n, 1)) for x in probe.reset_state())
        low, high = probe.env.action_space.low, probe.env.action_space.high
        zero = np.zeros((n, len(low)))
        qpos, qvel, warm, *_ = batch(
            qpos, qvel, np.zeros_like(qvel), np.ones(n, bool), np.zeros(n), zero
        )
        start = time.perf_counter()
        for t in range(steps):
            action = rng.uniform(low, high, (n, len(low)))
            settle, elapsed = np.zeros(n, bool), np.full(n, t + 1.0)
            qpos, qvel, warm, *_ = batch(qpos, qvel, warm, settle, elapsed, action)
    rate = n * steps / (time.perf_counter() - start)
    batch.close()
    return rate


def machine() -> str:
    """Return one line naming the CPU, the XLA devices and the library versions."""
    import envpool
    import jax
    import mujoco

    return (
        f"{cpu_name()}, Python {platform.python_version()}, jax {jax.__version__} "
        f"({len(jax.devices())} {jax.devices()[0].platform} devices), torch {th.__version__}, "
        f"SB3 {stable_baselines3.__version__}, envpool {envpool.__version__}, "
        f"mujoco {mujoco.__version__}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", default=",".join(TASKS), help="comma-separated env ids")
    parser.add_argument("--rollouts", type=int, default=2, help="PPO iterations per seed")
    cores = os.cpu_count() or 1
    parser.add_argument(
        "--xla-devices", type=int, default=cores, help="XLA CPU devices (default: one per core)"
    )
    args = parser.parse_args()
    os.environ["XLA_FLAGS"] = f"--xla_force_host_platform_device_count={args.xla_devices}"
    from perlin_rl.jax.ppo.trainer import train_many

    th.set_num_threads(1)
    load_before = os.getloadavg()
    rows = []
    for task in args.tasks.split(","):
        sb3 = sb3_rate(task, 1)
        steps = args.rollouts * ROLLOUT
        runs = train_many(
            task,
            ["perlin"],
            list(range(SEEDS)),
            steps,
            eval_every=steps,
            eval_episodes=1,
            samples="per_env",
        )
        alone = env_rate(task)
        rates = (runs.steps_per_second(), runs.steady_steps_per_second())
        rows.append((task, sb3, *rates, runs.compile_seconds, runs.host_setup_seconds, alone))
        print(
            f"({task}: run {runs.run_seconds:.0f} s, of which {runs.host_setup_seconds:.0f} s "
            f"building the host envs; compile {runs.compile_seconds:.0f} s)"
        )
    print(f"Machine: {machine()}")
    print(f"Load average (1, 5, 15 min) before: {load_before}, after: {os.getloadavg()}")
    print(
        f"{args.rollouts} PPO iterations ({args.rollouts * ROLLOUT} env steps) per seed, "
        f"{SEEDS} seeds vmapped; SB3's ideal aggregate is {cores} runs x its CPU-time rate.\n"
    )
    print(
        "The steady rate leaves out building the host envs (envpool's DMC pools, built afresh "
        "in each call from its lanes' seeds): a fixed cost per call, a small part of a 1M-step "
        "run. The ceiling is the env alone over SB3's ideal aggregate: the most any engine "
        "with this simulator can reach.\n"
    )
    print(
        "| task | SB3 steps per CPU s | SB3 ideal aggregate | JAX 20 seeds, steps/s (wall) "
        "| JAX steady, steps/s | x SB3's ideal (steady) | compile s | host env build s "
        "| env alone, steps/s | ceiling, x SB3's ideal |"
    )
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for task, sb3, wall, steady, compile_s, setup_s, alone in rows:
        ideal = cores * sb3
        cells = [
            task,
            f"{sb3:.0f}",
            f"{ideal:.0f}",
            f"{wall:.0f}",
            f"{steady:.0f}",
            f"{wall / ideal:.1f} ({steady / ideal:.1f})",
            f"{compile_s:.0f}",
            f"{setup_s:.1f}",
            f"{alone:.0f}",
            f"{alone / ideal:.1f}",
        ]
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
