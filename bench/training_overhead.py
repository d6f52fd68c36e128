"""Benchmark of PPO training throughput (env steps per second) with each exploration noise.

White, perlin, pink and gSDE through ``make_model``, plus SB3's plain ``MlpPolicy`` as the
reference without perlin-rl, side by side in one process on MountainCarContinuous-v0 (1 action
dim) and HalfCheetah-v5 (6 dims), 4 envs, in two settings: the paper's base hyper-parameters
(appendix C, table 1) and a collection-dominated one (the same with one epoch, so the rollout,
where the noise is drawn and the restarts happen, is most of the time). Repeats are
interleaved so load from other processes hits every variant alike, and every ratio is against
plain SB3. A second copy of plain SB3 (the control) runs beside them: its ratio to the first,
which can differ from 1 only by chance, shows how finely the method resolves a ratio on this
machine. Run: ``.venv/bin/python bench/training_overhead.py [--repeats 7] [--rollouts 3]
[--variants "sb3 MlpPolicy,white,perlin"] [--settings "collection-dominated"]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass

import stable_baselines3
import torch as th
from stable_baselines3 import PPO
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.vec_env import VecNormalize

from machine_info import cpu_name
from perlin_rl.sb3 import make_model

ENVS = ("MountainCarContinuous-v0", "HalfCheetah-v5")
REFERENCE = "sb3 MlpPolicy"
# The reference once more: its ratio to the reference is the method's resolution.
CONTROL = "sb3 MlpPolicy, control"
N_ENVS = 4
# Table 1: 2048 samples per rollout over 4 envs, batch 128, 10 epochs; gSDE 20 epochs, batch 2048.
BASE = {
    "n_steps": 2048 // N_ENVS,
    "batch_size": 128,
    "n_epochs": 10,
    "learning_rate": 2.5e-4,
    "gae_lambda": 0.95,
    "gamma": 0.99,
    "ent_coef": 0.0,
    "clip_range": 0.2,
    "max_grad_norm": 0.5,
    "policy_kwargs": {
        "net_arch": {"pi": [64, 64], "vf": [64, 64]},
        "activation_fn": th.nn.Tanh,
        "log_std_init": 0.0,
    },
}
GSDE = {"n_epochs": 20, "batch_size": 2048}
# Per setting: the PPO arguments, and gSDE's own on top of them.
SETTINGS: dict[str, tuple[dict, dict]] = {
    "table 1": (BASE, GSDE),
    # n_steps 512 x 4 envs, batch 128 as table 1, but one epoch: collection dominates.
    "collection-dominated": ({**BASE, "n_epochs": 1}, {"n_epochs": 1}),
}


def venv(env_id: str, seed: int) -> VecNormalize:
    """Return the paper's training env: 4 copies, observations and rewards normalised."""
    return VecNormalize(make_vec_env(env_id, n_envs=N_ENVS, seed=seed))


def variants(setting: str) -> dict[str, Callable[[VecNormalize, int], BaseAlgorithm]]:
    """Return, per variant, a function building its PPO model of ``setting`` on an env."""
    base, gsde_own = SETTINGS[setting]
    gsde = {**base, **gsde_own}

    def plain(env: VecNormalize, seed: int) -> BaseAlgorithm:
        return PPO("MlpPolicy", env, seed=seed, **base)

    return {
        REFERENCE: plain,
        CONTROL: plain,
        "white": lambda env, seed: make_model("PPO", env, noise="white", seed=seed, **base),
        "perlin": lambda env, seed: make_model(
            "PPO", env, noise="perlin", noise_kwargs={"k_speed": 0.33}, seed=seed, **base
        ),
        "pink": lambda env, seed: make_model("PPO", env, noise="pink", seed=seed, **base),
        "gsde": lambda env, seed: make_model(
            "PPO", env, noise="gsde", noise_kwargs={"sde_sample_freq": 4}, seed=seed, **gsde
        ),
    }


@dataclass
class Run:
    """One timed run: env steps, wall and CPU seconds of the whole learn and of collection."""

    steps: int
    wall: float
    cpu: float
    collect_cpu: float


def timed_run(
    build: Callable[[VecNormalize, int], BaseAlgorithm], env_id: str, seed: int, rollouts: int
) -> Run:
    """Time ``learn`` over ``rollouts`` PPO iterations, then one more rollout collection alone.

    CPU time of this process counts only our work, so it is far less disturbed by other
    processes on the machine than wall time; collection alone is where the noise is drawn.
    """
    model = build(venv(env_id, seed), seed)
    # A logger without outputs: SB3's default would create a /tmp/SB3-* folder per model.
    model.set_logger(Logger(folder=None, output_formats=[]))
    wall, cpu = time.perf_counter(), time.process_time()
    model.learn(rollouts * BASE["n_steps"] * N_ENVS)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    _, callback = model._setup_learn(BASE["n_steps"] * N_ENVS, reset_num_timesteps=False)
    callback.on_training_start(locals(), globals())
    collect = time.process_time()
    model.collect_rollouts(model.env, callback, model.rollout_buffer, BASE["n_steps"])
    collect = time.process_time() - collect
    model.get_env().close()
    steps = rollouts * BASE["n_steps"] * N_ENVS
    return Run(steps, wall, cpu, collect)


def forward_costs(
    builds: dict[str, Callable[[VecNormalize, int], BaseAlgorithm]], env_id: str, blocks: int
) -> dict[str, float]:
    """Return each variant's fastest time of one collection ``policy(obs)`` call, in us.

    As in ``collect_rollouts``: no gradients, the 4 envs' observations (no episode ends; the
    restarts happen in the env wrapper, outside this call). Blocks of 500 calls are
    interleaved across the variants; the fastest block is the least disturbed.
    """
    models = {name: build(venv(env_id, 0), 0) for name, build in builds.items()}
    best = dict.fromkeys(models, float("inf"))
    for _ in range(blocks):
        for name, model in models.items():
            obs = th.as_tensor(model.env.reset())
            start = time.process_time()
            with th.no_grad():
                for _ in range(500):
                    model.policy(obs)
            best[name] = min(best[name], (time.process_time() - start) / 500 * 1e6)
    for model in models.values():
        model.get_env().close()
    return best


def machine() -> str:
    """Return one line naming the CPU, the cores and the library versions."""
    return (
        f"{cpu_name()}, Python {platform.python_version()}, torch {th.__version__}"
        f" ({th.get_num_threads()} thread), SB3 {stable_baselines3.__version__}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="interleaved runs per variant")
    parser.add_argument("--rollouts", type=int, default=3, help="PPO iterations per run")
    parser.add_argument(
        "--variants",
        help=f"comma-separated variants to run (default all; {REFERENCE} and its control always)",
    )
    parser.add_argument(
        "--settings", help=f"comma-separated settings (default all: {', '.join(SETTINGS)})"
    )
    args = parser.parse_args()
    # SB3's advice for MLP policies on CPU; on a shared machine more threads only contend.
    th.set_num_threads(1)
    settings = list(SETTINGS)
    if args.settings:
        settings = [name.strip() for name in args.settings.split(",")]
        unknown = sorted(set(settings) - set(SETTINGS))
        if unknown:
            parser.error(f"unknown settings {unknown}; choose one of: {', '.join(SETTINGS)}")
    names = list(variants(settings[0]))
    if args.variants:
        chosen = {REFERENCE, CONTROL, *(name.strip() for name in args.variants.split(","))}
        unknown = sorted(chosen - set(names))
        if unknown:
            parser.error(f"unknown variants {unknown}; choose one of: {', '.join(names)}")
        names = [name for name in names if name in chosen]
    load_before = os.getloadavg()
    runs: dict[tuple[str, str, str], list[Run]] = {}
    for setting in settings:
        builds = variants(setting)
        for env_id in ENVS:
            timed_run(builds[REFERENCE], env_id, seed=0, rollouts=1)  # warm-up, not counted
            for repeat in range(args.repeats):
                # Rotate the order so no variant always runs first (or last) in a round.
                shift = repeat % len(names)
                for name in names[shift:] + names[:shift]:
                    run = timed_run(builds[name], env_id, seed=repeat, rollouts=args.rollouts)
                    runs.setdefault((setting, env_id, name), []).append(run)
    # One policy call does not depend on the epochs: measured once, with the first setting.
    first = {name: build for name, build in variants(settings[0]).items() if name in names}
    costs = {env_id: forward_costs(first, env_id, blocks=3 * args.repeats) for env_id in ENVS}
    load_after = os.getloadavg()
    print(f"Machine: {machine()}")
    print(f"Load average (1, 5, 15 min) before: {load_before}, after: {load_after}")
    print(
        f"{args.repeats} interleaved rounds (each variant once per round, in rotating order), "
        f"each run {args.rollouts} PPO iterations ({args.rollouts * BASE['n_steps'] * N_ENVS} "
        "env steps) plus one rollout collected alone. Rates: the best run of each variant; "
        f"ratios: the median over rounds of the variant's rate over {REFERENCE}'s in the same "
        "round, which cancels load that drifts between rounds, with their interquartile range; "
        f"{CONTROL!r} is plain SB3 again, so its ratio shows the resolution\n"
    )
    print(
        "| setting | env | noise | steps/s, CPU time | vs sb3 | steps/s, wall | vs sb3 "
        "| collection only, steps/s, CPU time | vs sb3 |"
    )
    print("| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    collected = BASE["n_steps"] * N_ENVS

    def rates(run: Run) -> tuple[float, float, float]:
        return run.steps / run.cpu, run.steps / run.wall, collected / run.collect_cpu

    for setting in settings:
        for env_id in ENVS:
            reference = [rates(r) for r in runs[(setting, env_id, REFERENCE)]]
            for name in names:
                mine = [rates(r) for r in runs[(setting, env_id, name)]]
                cells = [setting, env_id, name]
                for column in range(3):
                    # Other processes only ever slow a run down: the fastest run is the least
                    # disturbed estimate of a variant's own cost.
                    best = max(rate[column] for rate in mine)
                    ratios = [m[column] / r[column] for m, r in zip(mine, reference, strict=True)]
                    low, _, high = statistics.quantiles(ratios, n=4)
                    median = statistics.median(ratios)
                    cells += [f"{best:.0f}", f"{median:.3f} [{low:.3f}, {high:.3f}]"]
                print("| " + " | ".join(cells) + " |")
    print("\nOne collection `policy(obs)` call (4 envs, no gradients), fastest block, in us:\n")
    print("| env | " + " | ".join(names) + " |")
    print("| --- |" + " ---: |" * len(names))
    for env_id, cost in costs.items():
        reference = cost[REFERENCE]
        cells = [f"{us:.1f} ({us - reference:+.1f})" for us in cost.values()]
        print(f"| {env_id} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
