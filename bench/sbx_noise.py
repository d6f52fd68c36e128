"""Benchmark of sbx training throughput (env steps per second) with our noise and with sbx's own.

sbx's plain ``MlpPolicy`` (its white draws inside jit) against ``perlin_rl.sbx.make_model``
with white and Perlin noise, SAC's collection (no updates) and PPO on Pendulum-v1, side by side
in one process with interleaved repeats (load from other processes hits every variant alike);
each ratio is the median over repeats of ours / sbx's. Then the cost of one stochastic action by
the two ways eps can enter sbx's jitted sampling: from our numpy stream, or from a JAX noise
inside the jit.
Run: ``.venv/bin/python bench/sbx_noise.py [--repeats 3]``.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time
from collections.abc import Callable
from typing import Any

import jax
import numpy as np
import sbx
from sbx import PPO, SAC
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.env_util import make_vec_env

from machine_info import cpu_name
from perlin_rl.jax import make_jax_noise
from perlin_rl.noise import make_noise
from perlin_rl.sbx import make_model
from perlin_rl.sbx.policies import sample_squashed

REFERENCE = "sbx MlpPolicy"
SETTINGS: dict[str, tuple[type[BaseAlgorithm], int, int, dict[str, Any]]] = {
    # algo: (class, envs, steps per repeat, hyper-parameters)
    # SAC's updates are sbx's own code whatever the noise: gradient_steps=0 times what the
    # noise changes, the collection (a policy action per step from the first step on).
    "SAC": (SAC, 1, 1000, {"learning_starts": 0, "gradient_steps": 0}),
    "PPO": (PPO, 4, 2048, {"n_steps": 256, "batch_size": 256, "n_epochs": 4}),
}


def build(algo: str, variant: str) -> BaseAlgorithm:
    """Return a warmed-up model (jit compiled) of ``algo`` exploring with ``variant``."""
    cls, n_envs, _, kwargs = SETTINGS[algo]
    env = make_vec_env("Pendulum-v1", n_envs=n_envs, seed=0)
    if variant == REFERENCE:
        model = cls("MlpPolicy", env, seed=0, **kwargs)
    else:
        model = make_model(algo, env, noise=variant, seed=0, **kwargs)
    model.learn(kwargs.get("n_steps", 64) * n_envs)
    return model


def steps_per_second(model: BaseAlgorithm, steps: int) -> float:
    """Return env steps per second of one ``learn(steps)`` continuing the model."""
    start = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    return steps / (time.perf_counter() - start)


def training_rows(repeats: int) -> list[tuple[str, str, float, float]]:
    """Return (algo, variant, median steps/s, median ratio to sbx's own) per variant."""
    rows = []
    for algo, (_, _, steps, _) in SETTINGS.items():
        variants = (REFERENCE, "white", "perlin")
        models = {v: build(algo, v) for v in variants}
        rates: dict[str, list[float]] = {v: [] for v in variants}
        for _ in range(repeats):
            for variant in variants:
                rates[variant].append(steps_per_second(models[variant], steps))
        for variant in variants:
            ratios = [o / r for o, r in zip(rates[variant], rates[REFERENCE], strict=True)]
            rows.append(
                (algo, variant, statistics.median(rates[variant]), statistics.median(ratios))
            )
    return rows


def eps_route_rows(calls: int, rounds: int = 5) -> list[tuple[str, float]]:
    """Return (route, best us per stochastic SAC action) for eps from numpy and from JAX."""
    model = make_model("SAC", "Pendulum-v1", seed=0)
    actor = model.policy.actor_state
    obs = np.zeros((1, 3), np.float32)
    process = make_noise("perlin", (1, 1), seed=0)
    noise = make_jax_noise("perlin", 1)

    @jax.jit
    def jax_route(actor_state: Any, observations: jax.Array, state: Any) -> tuple[Any, Any]:
        eps, state = noise.sample(state)
        return sample_squashed(actor_state, observations, eps), state

    box = {"state": noise.init(jax.random.PRNGKey(0), 1)}

    def numpy_call() -> None:
        np.asarray(sample_squashed(actor, obs, process.sample()))

    def jax_call() -> None:
        action, box["state"] = jax_route(actor, obs, box["state"])
        np.asarray(action)

    routes: dict[str, Callable[[], None]] = {
        "eps from the numpy stream (ours)": numpy_call,
        "eps from a JAX noise inside the jit": jax_call,
    }
    best = {name: float("inf") for name in routes}
    for call in routes.values():
        call()  # compile
    for _ in range(rounds):
        for name, call in routes.items():
            start = time.perf_counter()
            for _ in range(calls):
                call()
            best[name] = min(best[name], (time.perf_counter() - start) / calls * 1e6)
    return list(best.items())


def main() -> None:
    """Print both tables as markdown, with the machine."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(
        f"{cpu_name()}, CPython {platform.python_version()}, sbx {sbx.__version__}, "
        f"jax {jax.__version__}"
    )
    print("\n| algo | exploration | steps / s | x sbx's own |\n| --- | --- | ---: | ---: |")
    for algo, variant, rate, ratio in training_rows(args.repeats):
        print(f"| {algo} | {variant} | {rate:.0f} | {ratio:.3f} |")
    print("\n| route | us / stochastic action |\n| --- | ---: |")
    for route, us in eps_route_rows(2000):
        print(f"| {route} | {us:.1f} |")


if __name__ == "__main__":
    main()
