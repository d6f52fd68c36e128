"""The jax engine of a sweep: an env's noises and seeds in one vmapped program, gSDE's in another.

It plans into the same results store as the SB3 backends and writes the same records, so
`perlin-rl report` reads its runs unchanged; the store's meta names the engine.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from perlin_rl.experiments.config import RunConfig, SweepConfig
from perlin_rl.experiments.store import EvalRecord, ResultsStore
from perlin_rl.experiments.sweep import SweepSummary, _exclusive, _summary, plan

ENGINE = "jax"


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


def _check(runs: Sequence[RunConfig], config: SweepConfig) -> None:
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


def run_jax_sweep(config: SweepConfig, out: str | Path) -> SweepSummary:
    """Run (or resume) a sweep with the jax engine: one compiled program per env (two with gSDE).

    :param config: the sweep (its PPO settings are the suite preset's)
    :param out: the output dir of the store
    :return: what the store holds afterwards
    :raises ValueError: an env, noise or setting the engine cannot run, or a store made by
        another engine
    """
    try:
        from perlin_rl.jax.ppo.trainer import train_many
    except ModuleNotFoundError as error:
        raise ValueError(
            f"the jax engine needs perlin-rl[jax] ({error}); install it, or choose one of: "
            "local, ray"
        ) from None
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with _exclusive(out), ResultsStore.in_dir(out) as store:
        engine = store.get_meta("engine")
        if engine not in (None, ENGINE) or (engine is None and store.counts()["complete"]):
            raise ValueError(f"{str(out)!r} holds runs of another engine; use another --out")
        _check(config.runs(), config)
        todo = plan(store, config)
        store.set_meta({"engine": ENGINE, "devices": _devices()})
        total = len(store.runs())
        for env in dict.fromkeys(run.env for run in todo):
            of_env = [run for run in todo if run.env == env]
            for program in _programs(of_env):
                _train_program(train_many, store, config, program)
        return _summary(store, total, {}, interrupted=False)


def _devices() -> str:
    """Name the devices the JAX half runs on, e.g. ``"2 x cpu"`` (the store's meta)."""
    import jax

    devices = jax.local_devices()
    kinds = dict.fromkeys(f"{d.platform} ({d.device_kind})" for d in devices)
    return f"{len(devices)} x {', '.join(kinds)}"


def _programs(runs: Sequence[RunConfig]) -> list[list[RunConfig]]:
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


def _train_program(
    train_many: Callable[..., object],
    store: ResultsStore,
    config: SweepConfig,
    runs: Sequence[RunConfig],
) -> None:
    """Train the runs of one env and program, completing each call's runs as it ends.

    Every noise of the runs trains on every seed of them; a (noise, seed) that is not one of
    the runs (it was complete before) is trained and not written again.
    """
    names = list(dict.fromkeys(run.noise.name for run in runs))
    specs = {run.noise.name: run for run in runs}
    seeds = sorted({run.seed for run in runs})
    run_ids = {(run.noise.name, run.seed): run.run_id for run in runs}
    for run in runs:
        store.start(run.run_id)
    last = time.perf_counter()

    def keep(lanes: Sequence[tuple[int, int]], evaluations: Any) -> None:
        nonlocal last
        now = time.perf_counter()
        wall, last = (now - last) / len(lanes), now
        for lane, (noise, seed) in enumerate(lanes):
            run_id = run_ids.get((names[noise], seeds[seed]))
            if run_id is not None:
                one = type(evaluations)(*(x[lane] for x in evaluations))
                store.complete(run_id, lane_records(one, config.eval_episodes), wall)

    train_many(
        runs[0].env,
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
    )
