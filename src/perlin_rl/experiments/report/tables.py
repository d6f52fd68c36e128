"""The report's statistics: final scores, per-env IQM estimates and normalised returns.

Pure functions of the store's runs and records (pandas frames in, frames and estimates out).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TypeAlias

import numpy as np
import pandas as pd

from perlin_rl.experiments.store.results_store import ResultsStore
from perlin_rl.metrics.statistics import iqm_ci, normalize_to_best, solve_rate_ci

# SB3's `ep_rew_mean` averages the returns of the last 100 training episodes.
TRAINING_EPISODES_WINDOW = 100


@dataclass(frozen=True)
class Estimate:
    """An IQM and its confidence interval over the runs of one env and noise.

    :param value: the IQM
    :param low: the lower bound (NaN with too few runs)
    :param high: the upper bound (NaN with too few runs)
    :param runs: the number of runs
    """

    value: float
    low: float
    high: float
    runs: int

    def __str__(self) -> str:
        if math.isnan(self.value):
            return "n/a"
        if math.isnan(self.low):
            return f"{self.value:.4g} (CI n/a, {self.runs} run)"
        return f"{self.value:.4g} [{self.low:.4g}, {self.high:.4g}]"


_NAN = Estimate(math.nan, math.nan, math.nan, 0)
# env -> noise -> metric ("return", "train_return", "success", "msj") -> its estimate, as
# `env_table` builds it.
EnvTable: TypeAlias = dict[str, dict[str, dict[str, Estimate]]]


def load_results(store: ResultsStore) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Read the complete runs and their records from a store.

    :param store: the store
    :return: (runs, records): one row per complete run; one row per record of those runs
    """
    runs = pd.DataFrame(store.runs("complete"))
    records = pd.DataFrame(store.records())
    if runs.empty or records.empty:
        return runs.iloc[0:0], records
    records = records[records["run_id"].isin(runs["run_id"])]
    return runs, records.merge(runs[["run_id", "env", "suite", "noise", "seed"]], on="run_id")


def final_scores(records: pd.DataFrame) -> pd.DataFrame:
    """One row per run: its last evaluation and the mean MSJ of its training rollouts.

    :param records: the records of `load_results`
    The two readings of "achieved episodic reward": `final_return` is the deterministic
    policy's evaluation return, `final_train_return` the return of the noisy training episodes
    as SB3's `ep_rew_mean` reports it (the last `TRAINING_EPISODES_WINDOW` episodes, or all
    there are).

    :return: columns run_id, env, suite, noise, seed, timestep, final_return, final_success,
        final_stochastic_return, final_train_return, eval_msj, train_msj
    """
    evals = records[records["kind"] == "eval"].sort_values("timestep")
    last = evals.groupby("run_id").tail(1).set_index("run_id")
    train = records[records["kind"] == "train"]
    train_msj = train.groupby("run_id")["msj"].mean()
    frame = last[["env", "suite", "noise", "seed", "timestep"]].copy()
    frame["final_return"] = last["return_mean"]
    frame["final_success"] = last["success_rate"]
    frame["final_stochastic_return"] = last["stochastic_return_mean"]
    frame["final_train_return"] = _last_episodes_return(train).reindex(frame.index)
    frame["eval_msj"] = last["msj"]
    frame["train_msj"] = train_msj.reindex(frame.index)
    return frame.reset_index()


def _last_episodes_return(train: pd.DataFrame) -> pd.Series:
    """Per run, the mean return of its last training episodes, weighted by the episodes.

    Records are taken from the end of training until they hold `TRAINING_EPISODES_WINDOW`
    episodes (the record that crosses it included), the window of SB3's `ep_rew_mean`.
    """
    ended = train[(train["episodes"] > 0) & train["return_mean"].notna()]
    ended = ended.sort_values("timestep", ascending=False)
    before = ended.groupby("run_id")["episodes"].cumsum() - ended["episodes"]
    window = ended[before < TRAINING_EPISODES_WINDOW]
    weighted = (window["return_mean"] * window["episodes"]).groupby(window["run_id"]).sum()
    return weighted / window.groupby("run_id")["episodes"].sum()


def solve_threshold(env_id: str) -> float | None:
    """Return the return above which gymnasium counts the env as solved, None if it sets none.

    :param env_id: an env id of the store, ``"<suite>/<task>"`` or a gymnasium id
    """
    import gymnasium

    _, _, task = env_id.rpartition("/")
    for candidate in (env_id, task):
        try:
            threshold = gymnasium.spec(candidate).reward_threshold
        except gymnasium.error.Error:
            continue
        return None if threshold is None else float(threshold)
    return None


def solve_rates(scores: pd.DataFrame, noises: list[str]) -> pd.DataFrame:
    """How many runs of each env and noise ended above the env's solve threshold.

    Both readings of the final return count: the deterministic evaluation and the training
    episodes (see `final_scores`). Envs without a threshold are left out.

    :param scores: the rows of `final_scores`
    :param noises: the noise order
    :return: one row per env and noise with columns env, noise, threshold, runs, solved_eval,
        solved_train and their Wilson 95% intervals (rate, low, high) as eval_ci, train_ci
    """
    rows = []
    for env, group in scores.groupby("env", sort=False):
        threshold = solve_threshold(str(env))
        if threshold is None:
            continue
        for noise in noises:
            runs = group[group["noise"] == noise]
            if runs.empty:
                continue
            solved_eval = int((runs["final_return"] > threshold).sum())
            solved_train = int((runs["final_train_return"] > threshold).sum())
            rows.append(
                {
                    "env": env,
                    "noise": noise,
                    "threshold": threshold,
                    "runs": len(runs),
                    "solved_eval": solved_eval,
                    "solved_train": solved_train,
                    "eval_ci": solve_rate_ci(solved_eval, len(runs)),
                    "train_ci": solve_rate_ci(solved_train, len(runs)),
                }
            )
    return pd.DataFrame(rows)


def training_successes(
    records: pd.DataFrame, scores: pd.DataFrame, noises: list[str]
) -> pd.DataFrame:
    """How often the training episodes of each env and noise succeeded: exploration at work.

    On a sparse-reward env (the mazes of figure 7) a final policy only solves the task if the
    noise found the goal during training; these counts show whether it did. A record's
    successes are its success rate times its episodes, so envs whose episodes all report
    `is_success` are counted exactly; envs without `is_success` are left out.

    :param records: the records of `load_results`
    :param scores: the rows of `final_scores`
    :param noises: the noise order
    :return: one row per env and noise (envs in record order) with columns env, noise, runs,
        episodes (training episodes that ended), successes (those that succeeded), runs_found
        (runs with at least one success) and final_by_seed (the final success rates by seed)
    """
    train = records[(records["kind"] == "train") & records["success_rate"].notna()]
    columns = ["env", "noise", "runs", "episodes", "successes", "runs_found", "final_by_seed"]
    if train.empty:
        return pd.DataFrame(columns=columns)
    train = train.assign(successes=(train["success_rate"] * train["episodes"]).round())
    per_run = train.groupby("run_id", sort=False).agg(
        env=("env", "first"),
        noise=("noise", "first"),
        episodes=("episodes", "sum"),
        successes=("successes", "sum"),
    )
    final_by_seed = {
        key: " ".join(f"{value:g}" for value in group)
        for key, group in scores.sort_values("seed").groupby(["env", "noise"])["final_success"]
    }
    rows = [
        [
            env,
            noise,
            len(group),
            int(group["episodes"].sum()),
            int(group["successes"].sum()),
            int((group["successes"] > 0).sum()),
            final_by_seed.get((env, noise), ""),
        ]
        for env, runs in per_run.groupby("env", sort=False)
        for noise in noises
        if not (group := runs[runs["noise"] == noise]).empty
    ]
    return pd.DataFrame(rows, columns=columns)


def _estimate(values: pd.Series, reps: int, seed: int) -> Estimate:
    values = values.dropna().to_numpy(dtype=float)
    if values.size == 0:
        return Estimate(math.nan, math.nan, math.nan, 0)
    return Estimate(*iqm_ci(values, reps=reps, seed=seed), runs=values.size)


def env_table(scores: pd.DataFrame, noises: list[str], reps: int, seed: int) -> EnvTable:
    """IQM and CI of final return, success and MSJ per env and noise.

    :param scores: the rows of `final_scores`
    :param noises: the noise order
    :param reps: bootstrap replications
    :param seed: the bootstrap seed
    :return: env -> noise -> metric ("return", "train_return", "success", "msj") -> estimate
    """
    table: EnvTable = {}
    for env, group in scores.groupby("env", sort=False):
        table[env] = {}
        for noise in noises:
            rows = group[group["noise"] == noise]
            if rows.empty:
                continue
            table[env][noise] = {
                "return": _estimate(rows["final_return"], reps, seed),
                "train_return": _estimate(rows["final_train_return"], reps, seed),
                "success": _estimate(rows["final_success"], reps, seed),
                "msj": _estimate(rows["train_msj"], reps, seed),
            }
    return table


def normalized_scores(table: EnvTable, noises: list[str]) -> pd.DataFrame:
    """Each env's IQM final return per noise, normalised to the env's best noise.

    :param table: the result of `env_table`
    :param noises: the noise order
    :return: a frame indexed by env with one column per noise (NaN where a noise has no run)
    """
    envs = list(table)
    raw = np.array(
        [[table[env].get(noise, {}).get("return", _NAN).value for env in envs] for noise in noises]
    )
    return pd.DataFrame(normalize_to_best(raw).T, index=envs, columns=noises)
