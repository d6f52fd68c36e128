"""Benchmark of the finger tasks' host steps: `FingerSteps` beside the gymnasium envs' step.

The jax engine steps dmc/finger-spin and dmc/finger-turn_hard on dm_control itself
(`perlin_rl.envs.dm_control_pool.DmControlEnvs`, one process here). Both rows step the same
envs of a call (its rows' envs in turn, episode ends reset through gymnasium), with the same
actions drawn beforehand; rounds interleaved so that load on a shared machine hits both alike,
best round reported. Beside them, MuJoCo's step alone (dm_control's legacy step: mj_step2,
mj_step, mj_step1) on the same envs: the physics limit.
Run: `.venv/bin/python bench/finger_steps.py [--envs 50 --steps 200 --rounds 5]`.
"""

from __future__ import annotations

import argparse
import platform
import time
from collections.abc import Callable

import mujoco
import numpy as np

from machine_info import cpu_name
from perlin_rl.envs.dm_control_pool import DmControlEnvs
from perlin_rl.envs.finger_steps import FINGER_TASKS


def pool(task: str, n_envs: int, fast: bool) -> Callable[[np.ndarray], object]:
    """Return one call of `n_envs` envs' steps, by FingerSteps or through gymnasium."""
    envs = DmControlEnvs(task)
    seeds = np.arange(n_envs)
    envs(seeds, np.ones(n_envs, bool), np.zeros((n_envs, 2)))
    if not fast:
        envs._steps = [None] * n_envs
    steps = np.zeros(n_envs, bool)
    return lambda actions: envs(seeds, steps, actions)


def physics_only(task: str, n_envs: int) -> Callable[[np.ndarray], object]:
    """Return one call of the same envs' MuJoCo steps alone (the action set, nothing read)."""
    envs = DmControlEnvs(task)
    envs(np.arange(n_envs), np.ones(n_envs, bool), np.zeros((n_envs, 2)))
    physics = [env.unwrapped._env.physics for env in envs._envs]
    handles = [(p.model.ptr, p.data.ptr, p.data.ctrl) for p in physics]

    def step(actions: np.ndarray) -> None:
        for (model, data, ctrl), action in zip(handles, actions, strict=True):
            ctrl[:] = action
            mujoco.mj_step2(model, data)
            mujoco.mj_step(model, data, 1)
            mujoco.mj_step1(model, data)

    return step


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=50)
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (args.steps, args.envs, 2))
    rows = {}
    for task in sorted(FINGER_TASKS):
        rows[task, "gymnasium env.step"] = pool(task, args.envs, fast=False)
        rows[task, "FingerSteps"] = pool(task, args.envs, fast=True)
        rows[task, "MuJoCo step alone"] = physics_only(task, args.envs)
    best = dict.fromkeys(rows, 0.0)
    for _ in range(args.rounds):
        for key, step in rows.items():
            start = time.perf_counter()
            for a in actions:
                step(a)
            rate = args.steps * args.envs / (time.perf_counter() - start)
            best[key] = max(best[key], rate)
    print(f"{cpu_name()}, Python {platform.python_version()}, MuJoCo {mujoco.__version__}")
    print(f"one process, {args.envs} envs; best of {args.rounds} rounds x {args.steps} steps")
    print("| task | step | env steps/s | us/env step | x gymnasium |")
    print("| --- | --- | ---: | ---: | ---: |")
    for (task, name), rate in best.items():
        ratio = rate / best[task, "gymnasium env.step"]
        print(f"| {task} | {name} | {rate:,.0f} | {1e6 / rate:.1f} | {ratio:.1f} |")


if __name__ == "__main__":
    main()
