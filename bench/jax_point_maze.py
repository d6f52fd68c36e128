"""Benchmark of the JAX v1 maze against the MuJoCo env: steps per second, and how far it departs.

Speed: `PerlinRL/MazeRandomGoal-v1` stepped with random actions, the gymnasium env (one env,
MuJoCo, time limit and auto-reset by hand) against `perlin_rl.jax.envs` vmapped over 64 envs
in one jitted `lax.scan` of 1000 steps (compile time apart), side by side in one process.

Departure: the JAX step is MuJoCo's physics with no contact acting. From the real env's state
at every step, one step of the real env, of the env with MuJoCo's contacts off, and of JAX;
printed per policy: how often MuJoCo's contacts act (any change of qvel or qpos over 1e-9), how
often the JAX step departs from the real one by more than 1e-4, and by how much it departs in
position and velocity when it does (median, 99th percentile, max).
Run: ``.venv/bin/python bench/jax_point_maze.py [--episodes 4]``.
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
from perlin_rl.jax.envs import make_jax_env

ENV = "PerlinRL/MazeRandomGoal-v1"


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=4, help="episodes per policy")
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
    print(f"# load average at the end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
