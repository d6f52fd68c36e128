"""The SB3 engine: one training run, a plain function from a RunConfig to its evaluation records.

Builds the envs and the PPO model of the config, trains with the evaluation callback, and
writes TensorBoard logs (and optionally the model) under the output dir.
"""

from __future__ import annotations

import re
import shutil
import warnings
from collections.abc import Iterable
from pathlib import Path

import torch
from stable_baselines3.common.logger import configure
from stable_baselines3.common.vec_env import VecNormalize
from tqdm import TqdmExperimentalWarning

from perlin_rl.experiments.config.run_config import RunConfig
from perlin_rl.experiments.engines.sb3_evaluation import EvaluationCallback
from perlin_rl.experiments.store.results_store import EvalRecord
from perlin_rl.silencers import tensorboard_thread_errors_deferred

# Evaluation envs are seeded apart from the training envs (which use seed .. seed + n_envs - 1).
EVAL_SEED_OFFSET = 1_000_003


def run_dir_name(run_id: str) -> str:
    """Return a file-system-safe name of a run id.

    :param run_id: e.g. "dmc/cartpole-swingup_sparse:perlin:3"
    :return: e.g. "dmc_cartpole-swingup_sparse__perlin__3"
    """
    return re.sub(r"[^A-Za-z0-9_.+-]", "_", run_id.replace(":", "__"))


def check_action_spaces(env_ids: Iterable[str]) -> None:
    """Check, before any run starts, that every env has the continuous Box actions noise needs.

    Builds one copy of each env (and closes it), so that a sweep over a Discrete env fails in
    one line before a worker starts or the store holds a row.

    :param env_ids: the env ids of a sweep or a train run
    :raises ValueError: naming the env and its action space
    """
    from perlin_rl.envs import make_single_env
    from perlin_rl.sb3.policies import check_box_action_space

    for env_id in dict.fromkeys(env_ids):
        env = make_single_env(env_id)
        try:
            check_box_action_space(env.action_space)
        except ValueError as error:
            raise ValueError(f"env {env_id!r}: {error}") from None
        finally:
            env.close()


def run_training(
    config: RunConfig, out: str | Path | None = None, progress_bar: bool = False
) -> list[EvalRecord]:
    """Train PPO on the config's env with its noise, evaluating as the config says.

    Every random thing follows `config.seed`: the same config gives the same records on CPU.
    Torch gets one thread: a sweep's parallelism is across runs, PPO's small MLPs are fastest
    on one thread anyway, and it makes every backend (and `train`) compute the same numbers.

    :param config: the run
    :param out: the output dir: TensorBoard logs go to out/tb/<run>/, the model (if
        `save_model`) to out/models/<run>.zip (and the VecNormalize statistics beside it);
        None writes no file
    :param progress_bar: show SB3's progress bar
    :return: the evaluation and training records, in time order
    """
    from perlin_rl.envs import actions_are, make_env
    from perlin_rl.sb3 import NoiseProgressCallback, make_model

    torch.set_num_threads(1)

    train_env = make_env(
        config.env,
        n_envs=config.n_envs,
        seed=config.seed,
        normalize=config.normalize,
        env_kwargs=config.env_kwargs,
    )
    eval_env = make_env(
        config.env,
        n_envs=min(config.n_envs, config.eval_episodes),
        seed=config.seed + EVAL_SEED_OFFSET,
        normalize=config.normalize,
        env_kwargs=config.env_kwargs,
    )
    if isinstance(eval_env, VecNormalize):
        # Evaluation uses the training statistics (synced before each evaluation), raw rewards.
        eval_env.training = False
        eval_env.norm_reward = False
    try:
        model = make_model(
            "PPO",
            train_env,
            noise=config.noise.kind,
            noise_kwargs=config.resolved_noise_kwargs(),
            seed=config.seed,
            **config.resolved_algo_kwargs(),
        )
        name = run_dir_name(config.run_id)
        if out is not None:
            tb_dir = Path(out) / "tb" / name
            # A rerun of an interrupted run replaces its partial logs.
            shutil.rmtree(tb_dir, ignore_errors=True)
            model.set_logger(configure(str(tb_dir), ["tensorboard"]))
        callback = EvaluationCallback(
            eval_env,
            config.eval_every,
            config.eval_episodes,
            actions_are(config.env),
            timesteps=config.timesteps,
        )
        with warnings.catch_warnings(), tensorboard_thread_errors_deferred():
            # SB3's progress bar is tqdm.rich, which warns that it is experimental.
            warnings.simplefilter("ignore", TqdmExperimentalWarning)
            # The progress callback gives a k_speed schedule its speed at each rollout's start.
            callbacks = [callback, NoiseProgressCallback()]
            model.learn(config.timesteps, callback=callbacks, progress_bar=progress_bar)
        if out is not None and config.save_model:
            models = Path(out) / "models"
            models.mkdir(parents=True, exist_ok=True)
            model.save(models / f"{name}.zip")
            if isinstance(train_env, VecNormalize):
                train_env.save(str(models / f"{name}.vecnormalize.pkl"))
    finally:
        train_env.close()
        eval_env.close()
    return callback.records
