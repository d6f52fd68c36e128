"""The jax engine of a sweep: an env's noises and seeds in one vmapped program, gSDE's in another.

The jax backend (`sweep.jax_backend`) runs it in one spawned process; the driver writes each
call's runs to the same store and records as the SB3 engine's, and the store's meta names the
engine, so `perlin-rl report` reads its runs unchanged.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from perlin_rl.experiments.config.run_config import RunConfig
from perlin_rl.experiments.config.sweep_config import SweepConfig
from perlin_rl.experiments.store.results_store import EvalRecord
from perlin_rl.extras import require_extra

ENGINE = "jax"
HOST_DEVICES_FLAG = "--xla_force_host_platform_device_count"
Message = tuple[Any, ...]
"""What the engine's process sends the driver: ("say", line), ("start", run_ids) as a call
(or the compile before its first call) begins to train them, ("done", run_id, records,
seconds) or ("error", traceback)."""


def one_xla_device_per_core() -> None:
    """Split XLA's CPU into one device per core, which `train_many` shards its lanes over.

    Takes effect only before jax is imported (XLA reads its flags once); a device count
    already in XLA_FLAGS is kept. GPUs are not affected.
    """
    flags = os.environ.get("XLA_FLAGS", "")
    if HOST_DEVICES_FLAG not in flags:
        flags = f"{flags} {HOST_DEVICES_FLAG}={len(os.sched_getaffinity(0))}"
    os.environ["XLA_FLAGS"] = flags.strip()


def _value(x: float) -> float | None:
    return None if not np.isfinite(x) else float(x)


def lane_records(evaluations: object, eval_episodes: int) -> list[EvalRecord]:
    """Turn one lane's evaluations into the store's eval and train records.

    Train records cover the period since the previous evaluation (their totals' differences).

    :param evaluations: one lane's `Evaluation` of `train_many`, arrays (evals,)
    :param eval_episodes: the episodes of each evaluation (deterministic, and noisy)
    """
    ev = type(evaluations)(*(np.asarray(x).astype(np.float64) for x in evaluations))
    records = []
    for k, step in enumerate(ev.timestep):
        records.append(
            EvalRecord(
                int(step),
                "eval",
                float(ev.return_mean[k]),
                float(ev.return_std[k]),
                float(ev.stochastic_return_mean[k]),
                float(ev.success_rate[k]),
                float(ev.msj[k]),
                eval_episodes,
            )
        )
        if k == 0:
            continue
        episodes = ev.train_episodes[k] - ev.train_episodes[k - 1]
        jerks = ev.train_jerk_count[k] - ev.train_jerk_count[k - 1]
        with np.errstate(invalid="ignore", divide="ignore"):
            returns = (ev.train_return_sum[k] - ev.train_return_sum[k - 1]) / episodes
            success = (ev.train_successes[k] - ev.train_successes[k - 1]) / episodes
            msj = (ev.train_jerk_sum[k] - ev.train_jerk_sum[k - 1]) / jerks
        records.append(
            EvalRecord(
                int(step),
                "train",
                _value(returns),
                None,
                None,
                _value(success),
                _value(msj),
                int(episodes),
            )
        )
    return records


def policy_std(config: SweepConfig) -> str:
    """Return the actor's std of a sweep: its `algo_kwargs.policy_kwargs.std`, as SB3 reads it.

    :param config: the sweep
    :return: "sb3" (the noisy policy's default) or "softplus"
    """
    return (config.algo_kwargs.get("policy_kwargs") or {}).get("std", "sb3")


def check_jax_sweep(config: SweepConfig) -> None:
    """Check that the jax engine can run a sweep: its extra, envs, env_kwargs, noises, settings.

    Sets up XLA's devices first (`one_xla_device_per_core`), as this imports jax.

    :param config: the sweep
    :raises ValueError: naming what the engine cannot run, and what it can
    """
    one_xla_device_per_core()
    try:
        import perlin_rl.jax.ppo.trainer  # noqa: F401
    except ModuleNotFoundError as error:
        raise ValueError(
            f"the jax engine needs perlin-rl[jax-trainer] ({error}); install it, or choose one of: "
            "local, ray"
        ) from None
    from perlin_rl.jax import JAX_EXPLORATIONS
    from perlin_rl.jax.envs import JAX_ENV_IDS, jax_env_kwargs, jax_gym_id

    policy_kwargs = config.algo_kwargs.get("policy_kwargs") or {}
    sb3_only = sorted(key for key in config.algo_kwargs if key != "policy_kwargs")
    sb3_only += sorted(f"policy_kwargs.{key}" for key in policy_kwargs if key != "std")
    if sb3_only:
        raise ValueError(
            f"the jax engine trains the suite preset (with algo_kwargs.policy_kwargs.std); "
            f"algo_kwargs {sb3_only} are SB3 arguments; choose the local or ray backend for them"
        )
    runs = config.runs()
    for run in runs:
        if jax_gym_id(run.env) not in JAX_ENV_IDS:
            raise ValueError(
                f"env {run.env!r} has no JAX version; choose one of: {', '.join(JAX_ENV_IDS)}"
            )
        allowed = jax_env_kwargs(run.env)
        unknown = sorted(set(config.env_kwargs) - set(allowed))
        if unknown:
            raise ValueError(
                f"the JAX version of {run.env!r} takes no env_kwarg {', '.join(unknown)}; "
                f"choose one of: {', '.join(allowed) or '(none)'}, or the local or ray backend"
            )
        if run.noise.kind not in JAX_EXPLORATIONS:
            raise ValueError(
                f"noise {run.noise.kind!r} has no JAX version; choose one of: "
                f"{', '.join(JAX_EXPLORATIONS)}"
            )
    if any(jax_gym_id(env).startswith("dm_control/") for env in {run.env for run in runs}):
        require_extra("the jax engine's DMC tasks", "envpool")


def store_meta(config: SweepConfig, ray_address: str | None = None) -> dict[str, str]:
    """Return what the store's meta says of the engine: its name, XLA's devices, the physics.

    :param config: the sweep
    :param ray_address: the Ray cluster whose tasks train the calls; None = this machine
    :return: {"engine": "jax", "devices": e.g. "2 x cpu (cpu)", "physics": JSON of what
        steps each env (`perlin_rl.jax.envs.physics_of`)}
    """
    from perlin_rl.jax.envs import physics_of

    envs = dict.fromkeys(run.env for run in config.runs())
    physics = {env: physics_of(env, **config.env_kwargs) for env in envs}
    meta = {"engine": ENGINE, "physics": json.dumps(physics)}
    if ray_address is not None:
        return {**meta, "devices": f"Ray tasks of a whole node each at {ray_address}"}
    one_xla_device_per_core()
    import jax

    devices = jax.local_devices()
    kinds = dict.fromkeys(f"{d.platform} ({d.device_kind})" for d in devices)
    return {**meta, "devices": f"{len(devices)} x {', '.join(kinds)}"}


def program_groups(runs: Sequence[RunConfig]) -> list[list[RunConfig]]:
    """Split one env's runs into the compiled programs that train them: noises, then gSDE.

    gSDE's actor, exploration and PPO settings (its preset column) differ from the noises',
    so its arms train in a program of their own.

    :param runs: the runs of one env
    :return: the non-empty groups, the noise arms' first
    """
    from perlin_rl.noise import GSDE

    groups = [
        [run for run in runs if run.noise.kind != GSDE],
        [run for run in runs if run.noise.kind == GSDE],
    ]
    return [group for group in groups if group]


def train_programs(
    config: SweepConfig, runs: Sequence[RunConfig], send: Callable[[Message], None]
) -> None:
    """Train runs env by env, program by program, sending each call's runs as it ends.

    :param config: the sweep (its PPO settings are the suite preset's)
    :param runs: the runs to train
    :param send: takes the messages: a line per phase and call, and each run's records
    """
    from perlin_rl.jax.ppo.trainer import train_many

    progress = {"done": 0, "total": len(runs)}
    for env in dict.fromkeys(run.env for run in runs):
        for program in program_groups([run for run in runs if run.env == env]):
            _train_program(train_many, config, program, send, progress)


def _train_program(
    train_many: Callable[..., object],
    config: SweepConfig,
    runs: Sequence[RunConfig],
    send: Callable[[Message], None],
    progress: dict[str, int],
) -> None:
    """Train the runs of one env and program, sending each call's runs as it ends.

    Every noise of the runs trains on every seed of them; a (noise, seed) that is not one of
    the runs (it was complete before) is trained and not sent.
    """
    from perlin_rl.jax.ppo.trainer import MAX_LANES, lane_width

    env = runs[0].env
    names = list(dict.fromkeys(run.noise.name for run in runs))
    specs = {run.noise.name: run for run in runs}
    seeds = sorted({run.seed for run in runs})
    run_ids = {(run.noise.name, run.seed): run.run_id for run in runs}
    order = [(noise, seed) for seed in seeds for noise in names]  # train_many's lanes
    width = lane_width(len(names), len(order), MAX_LANES)
    calls = math.ceil(len(order) / width)

    def start(call: int) -> None:
        lanes = order[call * width : (call + 1) * width]
        send(("start", [run_ids[lane] for lane in lanes if lane in run_ids]))

    send(("say", f"jax: compiling {env} ({len(names)} noises x {len(seeds)} seeds, {calls} calls)"))
    start(0)
    last = started = time.perf_counter()
    call = 0

    def compiled(seconds: float) -> None:
        nonlocal started
        started = time.perf_counter()
        send(("say", f"jax: compiled {env} in {seconds:.0f} s"))

    def keep(lanes: Sequence[tuple[int, int]], evaluations: Any) -> None:
        nonlocal last, started, call
        now = time.perf_counter()
        wall, last = (now - last) / len(lanes), now
        steps = len(lanes) * float(np.max(np.asarray(evaluations.timestep)[:, -1]))
        rate, started, call = steps / max(now - started, 1e-9), now, call + 1
        kept = [
            (lane, run_ids[names[noise], seeds[seed]])
            for lane, (noise, seed) in enumerate(lanes)
            if (names[noise], seeds[seed]) in run_ids
        ]
        progress["done"] += len(kept)
        # The call's line goes before its runs: the driver stops reading once every run is back.
        send(
            (
                "say",
                f"jax: {env} call {call}/{calls}: {progress['done']}/{progress['total']} runs "
                f"done, {rate:,.0f} steps/s",
            )
        )
        for lane, run_id in kept:
            one = type(evaluations)(*(x[lane] for x in evaluations))
            send(("done", run_id, lane_records(one, config.eval_episodes), wall))
        if call < calls:
            start(call)

    train_many(
        env,
        [specs[name].noise.kind for name in names],
        seeds,
        config.timesteps,
        eval_every=config.eval_every,
        eval_episodes=config.eval_episodes,
        suite=runs[0].suite,
        samples=config.samples,
        n_envs=config.n_envs,
        noise_params=[specs[name].resolved_noise_kwargs() for name in names],
        normalize=config.normalize,
        std=policy_std(config),
        env_kwargs=config.env_kwargs,
        on_part=keep,
        on_compiled=compiled,
    )
