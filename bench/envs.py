"""Benchmark of env steps per second: the MujocoMaze port beside gymnasium-robotics' PointMaze.

One process, one env each (the raw env, no wrappers), rounds interleaved so that load on a
shared machine hits every row alike; best round reported. Actions are drawn beforehand.
Run: `.venv/bin/python bench/envs.py [--steps 5000 --rounds 5]`.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import gymnasium as gym
import gymnasium_robotics
import numpy as np

import perlin_rl.envs  # noqa: F401  registers MujocoMaze/*

ENVS = (
    "MujocoMaze/PointUMaze-v1",
    "MujocoMaze/Point4Rooms-v1",
    "MujocoMaze/AntUMaze-v1",
    "PointMaze_UMaze-v3",
)


def steps_per_second(env: gym.Env, actions: np.ndarray) -> float:
    """Return the env steps per second over the given actions (resetting at episode ends)."""
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return len(actions) / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    gym.register_envs(gymnasium_robotics)
    envs, actions = {}, {}
    for k, env_id in enumerate(ENVS):
        env = gym.make(env_id).unwrapped
        env.reset(seed=k)
        env.action_space.seed(k)
        envs[env_id] = env
        actions[env_id] = np.stack([env.action_space.sample() for _ in range(args.steps)])
    best = dict.fromkeys(ENVS, 0.0)
    for _ in range(args.rounds):
        for env_id in ENVS:
            best[env_id] = max(best[env_id], steps_per_second(envs[env_id], actions[env_id]))
    machine = f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores"
    print(f"{machine}, Python {platform.python_version()}; best of {args.rounds} x {args.steps}")
    print("| env | steps/s | us/step |")
    print("| --- | ---: | ---: |")
    for env_id in ENVS:
        print(f"| {env_id} | {best[env_id]:,.0f} | {1e6 / best[env_id]:.1f} |")


if __name__ == "__main__":
    main()
