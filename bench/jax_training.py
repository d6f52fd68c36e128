"""Benchmark of aggregate PPO training throughput: the JAX trainer's vmapped seeds against SB3.

PPO with Perlin noise on MountainCarContinuous-v0, the paper's base preset (appendix C, table 1,
"total" reading: 4 envs x 512 steps per rollout), side by side in one process: SB3 through
``make_model`` (one torch thread, one run at a time: its aggregate over the machine's cores is
at best cores x its CPU-time rate), and ``perlin_rl.jax.ppo.train_many`` with 20 and 100 seeds
vmapped (one compiled program of at most 50 lanes, called twice for 100: see
``perlin_rl.jax.ppo.trainer.MAX_LANES``; compile time apart; the run includes one evaluation at the
start and one at the end, 2 + 2 episodes per seed). The lanes are split over ``--devices`` XLA
CPU devices (default one per core, as ``perlin-rl sweep --backend jax`` runs; 1 is XLA's own
default), set before jax starts.
Run: ``.venv/bin/python bench/jax_training.py [--seeds 20,100] [--rollouts 4] [--repeats 3]
[--devices N]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

# perlin_rl.sb3 first: it imports the old gym (pybullet's) quietly; SB3 would print its banner.
from perlin_rl.sb3 import make_model

# isort: split
import stable_baselines3
import torch as th
from stable_baselines3.common.logger import Logger

from machine_info import cpu_name
from perlin_rl.envs import make_env, preset
from perlin_rl.envs.presets import noise_kwargs

ENV = "MountainCarContinuous-v0"
ROLLOUT = 2048  # table 1's samples per rollout under the "total" reading


def sb3_rate(seed: int, rollouts: int) -> tuple[float, float]:
    """Train SB3's PPO for `rollouts` iterations; return its steps/s by wall and by CPU time."""
    env = make_env(ENV, n_envs=4, seed=seed)
    model = make_model(
        "PPO", env, noise="perlin", noise_kwargs=noise_kwargs("base"), seed=seed, **preset("base")
    )
    model.set_logger(Logger(folder=None, output_formats=[]))
    wall, cpu = time.perf_counter(), time.process_time()
    model.learn(rollouts * ROLLOUT)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    env.close()
    return rollouts * ROLLOUT / wall, rollouts * ROLLOUT / cpu


def machine() -> str:
    """Return one line naming the CPU, the cores, the XLA devices and the library versions."""
    import jax

    return (
        f"{cpu_name()}, Python {platform.python_version()}, "
        f"jax {jax.__version__} ({len(jax.devices())} {jax.devices()[0].platform} devices), "
        f"torch {th.__version__}, "
        f"SB3 {stable_baselines3.__version__}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="20,100", help="comma-separated numbers of seeds")
    parser.add_argument("--rollouts", type=int, default=4, help="PPO iterations per seed")
    parser.add_argument("--repeats", type=int, default=3, help="SB3 runs (best counted)")
    parser.add_argument(
        "--devices", type=int, default=os.cpu_count() or 1, help="XLA CPU devices (default: cores)"
    )
    args = parser.parse_args()
    os.environ["XLA_FLAGS"] = f"--xla_force_host_platform_device_count={args.devices}"
    from perlin_rl.jax.ppo.trainer import train_many

    th.set_num_threads(1)
    cores = os.cpu_count() or 1
    load_before = os.getloadavg()
    rows = []
    sb3 = [sb3_rate(seed, args.rollouts) for seed in range(args.repeats)]
    sb3_wall, sb3_cpu = max(r[0] for r in sb3), max(r[1] for r in sb3)
    rows.append(("SB3 PPO, 1 run", 1, sb3_wall, sb3_cpu, None))
    for n_seeds in (int(s) for s in args.seeds.split(",")):
        steps = args.rollouts * ROLLOUT
        runs = train_many(
            ENV, ["perlin"], list(range(n_seeds)), steps, eval_every=steps, eval_episodes=2
        )
        total = runs.timesteps * n_seeds
        cpu_rate = total / runs.run_cpu_seconds
        rows.append(
            (
                f"JAX, {n_seeds} seeds vmapped",
                n_seeds,
                runs.steps_per_second(),
                cpu_rate,
                runs.compile_seconds,
            )
        )
        print(
            f"({n_seeds} seeds: {total} steps, run {runs.run_seconds:.1f} s wall, "
            f"{runs.run_cpu_seconds:.1f} s CPU; compile {runs.compile_seconds:.0f} s)",
            flush=True,
        )
    load_after = os.getloadavg()
    print(f"Machine: {machine()}")
    print(f"Load average (1, 5, 15 min) before: {load_before}, after: {load_after}")
    print(
        f"{args.rollouts} PPO iterations ({args.rollouts * ROLLOUT} env steps) per seed; SB3 "
        f"best of {args.repeats}. SB3's aggregate over the {cores} cores is at best {cores} "
        f"runs x its CPU-time rate = {cores * sb3_cpu:.0f} steps/s; the JAX program runs its "
        f"lanes on {args.devices} XLA device(s), its wall rate is its aggregate.\n"
    )
    print(
        "| trainer | seeds | steps/s, wall | steps/s per CPU second | x SB3, per CPU second "
        "| x SB3's ideal aggregate, wall | compile s |"
    )
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for name, seeds, wall, cpu, compile_s in rows:
        cells = [
            name,
            str(seeds),
            f"{wall:.0f}",
            f"{cpu:.0f}",
            f"{cpu / sb3_cpu:.1f}",
            f"{wall / (cores * sb3_cpu):.1f}",
            "" if compile_s is None else f"{compile_s:.0f}",
        ]
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
