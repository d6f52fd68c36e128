"""Open-loop reach rates of the custom mazes v1: how often pure noise finds the goal.

A zero-mean Gaussian policy of std 1 whose eps come from each noise process
(``perlin_rl.noise.make_noise``), actions clipped to the box, 1000-step episodes from the
start; prints the share of episodes that reach the goal (for docs/envs.md). Not a speed bench.
    python bench/maze_reach.py [--episodes 200]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import perlin_rl.envs  # noqa: F401  registers PerlinRL/*
from perlin_rl.noise import make_noise

NOISES = (
    ("white", "white", {}),
    ("perlin k0.33", "perlin", {"k_speed": 0.33}),
    ("perlin k0.1", "perlin", {"k_speed": 0.1}),
    ("perlin k0.05", "perlin", {"k_speed": 0.05}),
    ("pink", "pink", {"seq_len": 1000}),
    ("halfbeta", "halfbeta", {"seq_len": 1000}),
)
ENVS = ("PerlinRL/MazeStatic-v1", "PerlinRL/MazeRandomGoal-v1")


def reach_count(env_id: str, kind: str, params: dict, episodes: int) -> int:
    """Return how many of `episodes` open-loop episodes reach the goal."""
    env = gym.make(env_id)
    low, high = env.action_space.low, env.action_space.high
    hits = 0
    for episode in range(episodes):
        noise = make_noise(kind, (1, 2), seed=episode, **params)
        env.reset(seed=episode)
        terminated = truncated = False
        while not (terminated or truncated):
            action = np.clip(noise.sample()[0], low, high)
            _, _, terminated, truncated, info = env.step(action)
        hits += bool(info["is_success"])
    return hits


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=200)
    args = parser.parse_args()
    print(f"| noise | {' | '.join(e.split('/')[1] for e in ENVS)} |")
    print("| --- |" + " --- |" * len(ENVS))
    for name, kind, params in NOISES:
        cells = []
        for env_id in ENVS:
            start = time.perf_counter()
            hits = reach_count(env_id, kind, params, args.episodes)
            p = hits / args.episodes
            se = (p * (1 - p) / args.episodes) ** 0.5
            cells.append(f"{hits}/{args.episodes} ({100 * p:.1f} % +- {100 * se:.1f})")
            print(f"  [{name} {env_id}: {time.perf_counter() - start:.0f} s]", flush=True)
        print(f"| {name} | {' | '.join(cells)} |", flush=True)


if __name__ == "__main__":
    main()
