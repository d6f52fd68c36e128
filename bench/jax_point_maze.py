"""Benchmark of the JAX v1 maze against the MuJoCo env: steps per second, and how far it departs.

Speed: `PerlinRL/MazeRandomGoal-v1` stepped with random actions, the gymnasium env (one env,
MuJoCo, time limit and auto-reset by hand) against `perlin_rl.jax.envs` vmapped over 64 envs
in one jitted `lax.scan` of 1000 steps (compile time apart), side by side in one process.

Departure: the JAX step is MuJoCo's physics with no contact acting. From the real env's state
at every step, one step of the real env, of the env with MuJoCo's contacts off, and of JAX;
printed per policy: how often MuJoCo's contacts act (any change of qvel or qpos over 1e-9), how
often the JAX step departs from the real one by more than 1e-4, and by how much it departs in
position and velocity when it does (median, 99th percentile, max).

Exploration: what the departure does to an episode of noise alone, the untrained policy of
table 1 (mean 0, std 1: the executed action is eps clipped to the action box) from the start of
`PerlinRL/MazeStatic-v1`. Each episode's eps sequence (numpy noise of `perlin_rl.noise`, seeded
by the episode) drives the real env and the JAX env from the same reset state; printed per
noise: how many episodes reach the goal, how many of the maze's 7 x 7 cells an episode visits
and how far along the corridors it gets (cells from the start), in each env, and the paired
mean difference of cells visited with its 95% interval.
Run: ``.venv/bin/python bench/jax_point_maze.py [--episodes 4] [--exploration-episodes 200]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from collections.abc import Callable

import gymnasium as gym
import jax
import jax.numpy as jnp
import mujoco
import numpy as np

import perlin_rl.envs  # noqa: F401  (registers the gymnasium ids)
from machine_info import cpu_name
from perlin_rl.envs.maze_layout import LAYOUT, START_CELL
from perlin_rl.envs.mujoco_maze.corners import CELL_SIZE
from perlin_rl.jax.envs import make_jax_env
from perlin_rl.noise import make_noise

ENV = "PerlinRL/MazeRandomGoal-v1"
STATIC = "PerlinRL/MazeStatic-v1"
EXPLORATION_NOISES: dict[str, tuple[str, dict[str, float]]] = {
    "white": ("white", {}),
    "perlin, k_speed 0.33": ("perlin", {"k_speed": 0.33}),
    "perlin, k_speed 0.1": ("perlin", {"k_speed": 0.1}),
    "perlin, k_speed 0.05": ("perlin", {"k_speed": 0.05}),
    "pink": ("pink", {}),
    "halfbeta": ("halfbeta", {}),
}


def mujoco_rate(steps: int) -> float:
    """Step the gymnasium env with random actions; return its steps/s."""
    env = gym.make(ENV)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (steps, 2)).astype(np.float32) * [1, 0.25]
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def jax_rate(n_envs: int, steps: int, repeats: int) -> tuple[float, float]:
    """Return the JAX env's steps/s over all envs and its compile seconds."""
    env, params = make_jax_env(ENV)

    def run(key: jax.Array) -> jax.Array:
        _, state = jax.vmap(env.reset, in_axes=(0, None))(jax.random.split(key, n_envs), params)

        def one(state: object, k: jax.Array) -> tuple[object, jax.Array]:
            action = jax.random.uniform(k, (n_envs, 2), minval=-1.0, maxval=1.0)
            keys = jax.random.split(k, n_envs)
            _, state, reward, *_ = jax.vmap(env.step, in_axes=(0, 0, 0, None))(
                keys, state, action, params
            )
            return state, reward

        return jax.lax.scan(one, state, jax.random.split(key, steps))[1].sum()

    start = time.perf_counter()
    compiled = jax.jit(run).lower(jax.random.key(0)).compile()
    compile_seconds = time.perf_counter() - start
    jax.block_until_ready(compiled(jax.random.key(1)))
    start = time.perf_counter()
    for r in range(repeats):
        jax.block_until_ready(compiled(jax.random.key(2 + r)))
    return n_envs * steps * repeats / (time.perf_counter() - start), compile_seconds


def random_policy(rng: np.random.Generator, obs: np.ndarray) -> np.ndarray:
    """Uniform actions in the box."""
    return rng.uniform(-1, 1, 2) * [1.0, 0.25]


def wall_runs(rng: np.random.Generator, obs: np.ndarray) -> np.ndarray:
    """Full speed ahead, turning a little: runs along and into walls."""
    return np.array([1.0, rng.uniform(-0.05, 0.05)])


def slow_wander(rng: np.random.Generator, obs: np.ndarray) -> np.ndarray:
    """Small forward steps, random turns (a cautious policy)."""
    return np.array([rng.uniform(0.0, 0.3), rng.uniform(-0.25, 0.25)])


POLICIES: dict[str, Callable[[np.random.Generator, np.ndarray], np.ndarray]] = {
    "random": random_policy,
    "wall runs": wall_runs,
    "slow wander": slow_wander,
}


def departure(policy: Callable, episodes: int) -> dict[str, float]:
    """One step of real MuJoCo, contact-free MuJoCo and JAX from the real state, every step."""
    env, params = make_jax_env(ENV)
    step = jax.jit(env.step)
    _, template = env.reset(jax.random.key(0), params)
    real, free = gym.make(ENV), gym.make(ENV)
    free.unwrapped.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    contacts, departs, dpos, dvel, steps, drift = 0, 0, [], [], 0, []
    for episode in range(episodes):
        obs, _ = real.reset(seed=episode)
        free.reset(seed=episode)
        r, f = real.unwrapped, free.unwrapped
        f.goals = r.goals
        rng = np.random.default_rng(episode)
        running = None
        for _ in range(1000):
            action = policy(rng, obs).astype(np.float32)
            f.set_state(r.data.qpos.copy(), r.data.qvel.copy())
            f.t = r.t
            state = template.replace(
                qpos=jnp.asarray(r.data.qpos.copy(), jnp.float32),
                qvel=jnp.asarray(r.data.qvel.copy(), jnp.float32),
                goal=jnp.asarray(r.goals[0][:2], jnp.float32),
                time=r.t,
            )
            running = state if running is None else running
            obs, _, terminated, truncated, _ = real.step(action)
            free_obs = free.step(action)[0]
            got = np.asarray(
                step(jax.random.key(0), state, action, params)[-1]["final_observation"]
            )
            running = step(jax.random.key(0), running, action, params)[1]
            steps += 1
            contacts += np.abs(obs - free_obs).max() > 1e-9
            gap = np.abs(got - obs)
            if gap.max() > 1e-4:
                departs += 1
                dpos.append(np.hypot(*(got[:2] - obs[:2])))
                dvel.append(gap[3:6].max())
            if terminated or truncated:
                break
        drift.append(np.hypot(*(np.asarray(running.qpos[:2]) - obs[:2])))
    pct = np.percentile(dpos, [50, 99, 100]) if dpos else np.zeros(3)
    vel = np.percentile(dvel, [50, 99, 100]) if dvel else np.zeros(3)
    return {"steps": steps, "contacts": contacts / steps, "departs": departs / steps,
            "pos": pct, "vel": vel, "drift": np.median(drift)}  # fmt: skip


def corridor_distances() -> dict[tuple[int, int], int]:
    """Return each open cell of the layout with its distance in cells from the start (BFS)."""
    distance, frontier = {START_CELL: 0}, [START_CELL]
    while frontier:
        r, c = frontier.pop(0)
        for cell in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
            if LAYOUT[cell[0]][cell[1]] != "#" and cell not in distance:
                distance[cell] = distance[(r, c)] + 1
                frontier.append(cell)
    return distance


def visited(positions: np.ndarray, distance: dict[tuple[int, int], int]) -> tuple[int, int]:
    """Return the number of maze cells a path of (x, y) visits and the furthest one's distance."""
    rows = START_CELL[0] - np.rint(positions[:, 1] / CELL_SIZE).astype(int)
    cols = START_CELL[1] + np.rint(positions[:, 0] / CELL_SIZE).astype(int)
    cells = set(zip(rows.tolist(), cols.tolist(), strict=True))
    return len(cells), max(distance.get(cell, 0) for cell in cells)


def exploration(kind: str, params: dict[str, float], episodes: int) -> dict[str, np.ndarray]:
    """Noise-only episodes in the real env and in JAX from the same state, the same eps."""
    env, env_params = make_jax_env(STATIC)
    _, template = env.reset(jax.random.key(0), env_params)

    def run(state: object, actions: jax.Array) -> tuple[jax.Array, ...]:
        def one(s: object, a: jax.Array) -> tuple[object, tuple[jax.Array, ...]]:
            _, s, _, terminated, truncated, info = env.step(jax.random.key(0), s, a, env_params)
            return s, (info["final_observation"][:2], terminated | truncated, info["is_success"])

        return jax.lax.scan(one, state, actions)[1]

    jax_episode = jax.jit(run)
    real = gym.make(STATIC)
    low, high = real.action_space.low, real.action_space.high
    distance = corridor_distances()
    out: dict[str, list] = {f"{k}_{e}": [] for k in ("success", "cells", "far") for e in "mj"}
    for episode in range(episodes):
        noise = make_noise(kind, (1, 2), seed=episode, **params)
        actions = np.clip([noise.sample()[0] for _ in range(1000)], low, high).astype(np.float32)
        real.reset(seed=episode)
        r = real.unwrapped
        state = template.replace(
            qpos=jnp.asarray(r.data.qpos.copy(), jnp.float32),
            qvel=jnp.asarray(r.data.qvel.copy(), jnp.float32),
            goal=jnp.asarray(r.goals[0][:2], jnp.float32),
            time=0,
        )
        path, success = [], False
        for action in actions:
            obs, _, terminated, truncated, info = real.step(action)
            path.append(obs[:2])
            if terminated or truncated:
                success = bool(info["is_success"])
                break
        positions, done, reached = (np.asarray(x) for x in jax_episode(state, actions))
        end = int(np.argmax(done)) if done.any() else len(actions) - 1
        for engine, xy, got in (
            ("m", np.array(path), success),
            ("j", positions[: end + 1], reached[end]),
        ):
            cells, far = visited(xy, distance)
            out[f"success_{engine}"].append(bool(got))
            out[f"cells_{engine}"].append(cells)
            out[f"far_{engine}"].append(far)
    return {key: np.array(value) for key, value in out.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=4, help="episodes per policy")
    parser.add_argument(
        "--exploration-episodes", type=int, default=200, help="noise-only episodes per noise"
    )
    args = parser.parse_args()
    print(
        f"# {cpu_name()}, Python {platform.python_version()}, jax {jax.__version__}, "
        f"mujoco {mujoco.__version__}; load average {os.getloadavg()[0]:.1f}"
    )
    gym_rate = mujoco_rate(20_000)
    rate, compile_seconds = jax_rate(64, 1000, 3)
    print("| env | steps/s |\n|---|---:|")
    print(f"| MuJoCo (gymnasium, 1 env) | {gym_rate:,.0f} |")
    print(f"| JAX, vmap over 64 envs (compile {compile_seconds:.1f} s) | {rate:,.0f} |")
    print(
        "\n| policy | steps | MuJoCo contacts act | JAX departs > 1e-4 | "
        "position gap: median, 99%, max | velocity gap: median, 99%, max | "
        "free-running position gap at the episode's end (median) |\n"
        "|---|---:|---:|---:|---|---|---:|"
    )
    for name, policy in POLICIES.items():
        d = departure(policy, args.episodes)
        pos = ", ".join(f"{x:.3g}" for x in d["pos"])
        vel = ", ".join(f"{x:.3g}" for x in d["vel"])
        print(
            f"| {name} | {d['steps']} | {d['contacts']:.1%} | {d['departs']:.1%} | {pos} | "
            f"{vel} | {d['drift']:.3g} |"
        )
    n = args.exploration_episodes
    print(
        f"\n| noise ({n} episodes) | reach the goal: MuJoCo, JAX | cells visited: MuJoCo, JAX | "
        "JAX - MuJoCo [95% CI] | furthest cell: MuJoCo, JAX |\n|---|---|---|---|---|"
    )
    for name, (kind, params) in EXPLORATION_NOISES.items():
        e = exploration(kind, params, n)
        diff = e["cells_j"] - e["cells_m"]
        half = 1.96 * diff.std(ddof=1) / np.sqrt(n)
        print(
            f"| {name} | {e['success_m'].sum()}, {e['success_j'].sum()} | "
            f"{e['cells_m'].mean():.2f}, {e['cells_j'].mean():.2f} | "
            f"{diff.mean():+.2f} [{diff.mean() - half:+.2f}, {diff.mean() + half:+.2f}] | "
            f"{e['far_m'].mean():.2f}, {e['far_j'].mean():.2f} |"
        )
    print(f"# load average at the end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
