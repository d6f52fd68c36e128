"""The report of an output dir: tables and the paper's figures, computed from its store alone.

Writes DIR/report.md and DIR/figures/*.png: per-env IQM with bootstrap CIs, learning curves,
mean squared jerk, how often training episodes succeeded (for envs with `is_success`), and
per-suite returns normalised to the best noise (figures 8, 9, 20).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import EngFormatter

from perlin_rl.experiments.store import ResultsStore, utc_now
from perlin_rl.metrics.statistics import (
    iqm_ci,
    iqm_curve_ci,
    mean_se,
    normalize_to_best,
)

REPORT_NAME = "report.md"
FIGURES_DIR = "figures"
# Figure 9 and 20(a) aggregate the benchmark suites without these two exploration tests.
EXCLUDED_FROM_AGGREGATE = ("mountaincar", "mazes")
PANELS_PER_PAGE = 12
_COLUMNS = 4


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
    :return: columns run_id, env, suite, noise, seed, timestep, final_return, final_success,
        final_stochastic_return, eval_msj, train_msj
    """
    evals = records[records["kind"] == "eval"].sort_values("timestep")
    last = evals.groupby("run_id").tail(1).set_index("run_id")
    train_msj = records[records["kind"] == "train"].groupby("run_id")["msj"].mean()
    frame = last[["env", "suite", "noise", "seed", "timestep"]].copy()
    frame["final_return"] = last["return_mean"]
    frame["final_success"] = last["success_rate"]
    frame["final_stochastic_return"] = last["stochastic_return_mean"]
    frame["eval_msj"] = last["msj"]
    frame["train_msj"] = train_msj.reindex(frame.index)
    return frame.reset_index()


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


def env_table(
    scores: pd.DataFrame, noises: list[str], reps: int, seed: int
) -> dict[str, dict[str, dict[str, Estimate]]]:
    """IQM and CI of final return, success and MSJ per env and noise.

    :param scores: the rows of `final_scores`
    :param noises: the noise order
    :param reps: bootstrap replications
    :param seed: the bootstrap seed
    :return: env -> noise -> metric ("return", "success", "msj") -> estimate
    """
    table: dict[str, dict[str, dict[str, Estimate]]] = {}
    for env, group in scores.groupby("env", sort=False):
        table[env] = {}
        for noise in noises:
            rows = group[group["noise"] == noise]
            if rows.empty:
                continue
            table[env][noise] = {
                "return": _estimate(rows["final_return"], reps, seed),
                "success": _estimate(rows["final_success"], reps, seed),
                "msj": _estimate(rows["train_msj"], reps, seed),
            }
    return table


def normalized_scores(
    table: dict[str, dict[str, dict[str, Estimate]]], noises: list[str]
) -> pd.DataFrame:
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


_NAN = Estimate(math.nan, math.nan, math.nan, 0)


def _colors(noises: list[str]) -> dict[str, tuple]:
    cmap = colormaps["tab10"]
    return {noise: cmap(i % 10) for i, noise in enumerate(noises)}


def _pages(items: list[str]) -> list[list[str]]:
    return [items[i : i + PANELS_PER_PAGE] for i in range(0, len(items), PANELS_PER_PAGE)]


def _grid(count: int) -> tuple[Figure, np.ndarray]:
    cols = min(_COLUMNS, count)
    rows = math.ceil(count / cols)
    # The object API without pyplot: no global figure state, no GUI backend.
    figure = Figure(figsize=(4.2 * cols, 3.2 * rows))
    axes = figure.subplots(rows, cols, squeeze=False)
    for axis in axes.flat[count:]:
        axis.set_visible(False)
    return figure, axes


def _save(figure: Figure, path: Path) -> None:
    figure.tight_layout()
    figure.savefig(path, dpi=110)


def plot_curves(
    records: pd.DataFrame,
    envs: list[str],
    noises: list[str],
    path: Path,
    reps: int,
    seed: int,
) -> None:
    """Learning curves (figures 10-19): IQM evaluation return over runs with 95% CI bands.

    :param records: the records of `load_results`
    :param envs: the envs of the page, one panel each
    :param noises: the noise order
    :param path: the PNG to write
    :param reps: bootstrap replications
    :param seed: the bootstrap seed
    """
    colors = _colors(noises)
    figure, axes = _grid(len(envs))
    evals = records[records["kind"] == "eval"]
    for axis, env in zip(axes.flat, envs, strict=False):
        for noise in noises:
            rows = evals[(evals["env"] == env) & (evals["noise"] == noise)]
            if rows.empty:
                continue
            # Only the evaluation points every run of the group reached form the curve.
            curves = rows.pivot_table(index="run_id", columns="timestep", values="return_mean")
            curves = curves.dropna(axis=1)
            point, low, high = iqm_curve_ci(curves.to_numpy(), reps=reps, seed=seed)
            steps = curves.columns.to_numpy()
            axis.plot(steps, point, color=colors[noise], label=noise)
            if not np.isnan(low).all():
                axis.fill_between(steps, low, high, color=colors[noise], alpha=0.2, linewidth=0)
        axis.set_title(env, fontsize=9)
        axis.set_xlabel("environment steps")
        axis.xaxis.set_major_formatter(EngFormatter(sep=""))
        axis.set_ylabel("IQM return")
        axis.legend(fontsize=7)
    _save(figure, path)


def plot_msj(
    table: dict[str, dict[str, dict[str, Estimate]]],
    envs: list[str],
    noises: list[str],
    path: Path,
) -> None:
    """Smoothness (figures 21-30): IQM mean squared jerk of training actions with 95% CIs.

    :param table: the result of `env_table`
    :param envs: the envs of the page, one panel each
    :param noises: the noise order
    :param path: the PNG to write
    """
    colors = _colors(noises)
    figure, axes = _grid(len(envs))
    for axis, env in zip(axes.flat, envs, strict=False):
        present = [
            n for n in noises if n in table[env] and not math.isnan(table[env][n]["msj"].value)
        ]
        values = np.array([table[env][n]["msj"].value for n in present])
        low = np.array([table[env][n]["msj"].low for n in present])
        high = np.array([table[env][n]["msj"].high for n in present])
        errors = np.nan_to_num(np.vstack([values - low, high - values]))
        axis.bar(present, values, yerr=errors, color=[colors[n] for n in present], capsize=3)
        if values.size and values.min() > 0 and values.max() / values.min() > 100:
            axis.set_yscale("log")
        axis.set_title(env, fontsize=9)
        axis.set_ylabel("IQM MSJ (lower is smoother)")
        axis.tick_params(axis="x", labelrotation=30, labelsize=8)
    _save(figure, path)


def _bar_panel(axis: Axes, normalised: pd.DataFrame, title: str, colors: dict) -> None:
    mean, se = mean_se(normalised.to_numpy().T, axis=1)
    noises = list(normalised.columns)
    axis.bar(noises, mean, yerr=se, color=[colors[n] for n in noises], capsize=3)
    axis.set_ylim(0, 1.1)
    axis.set_title(f"{title} ({len(normalised)} envs)", fontsize=9)
    axis.set_ylabel("normalised return, mean ± SE")
    axis.tick_params(axis="x", labelrotation=30, labelsize=8)


def plot_normalized(
    normalised: pd.DataFrame, groups: dict[str, list[str]], noises: list[str], path: Path
) -> None:
    """Bars of the mean and SE over envs of returns normalised to the best noise.

    :param normalised: the result of `normalized_scores`
    :param groups: panel title -> the envs it aggregates
    :param noises: the noise order
    :param path: the PNG to write
    """
    colors = _colors(noises)
    figure, axes = _grid(len(groups))
    for axis, (title, envs) in zip(axes.flat, groups.items(), strict=False):
        _bar_panel(axis, normalised.loc[envs], title, colors)
    _save(figure, path)


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in text)


def _markdown_table(header: list[str], rows: list[list[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return lines + ["| " + " | ".join(row) + " |" for row in rows]


def write_report(out_dir: str | Path, reps: int = 2000, seed: int = 0) -> Path:
    """Write DIR/report.md and DIR/figures/*.png from the store of an output dir.

    :param out_dir: the output dir of a sweep or a train run
    :param reps: bootstrap replications of every confidence interval
    :param seed: the bootstrap seed (same store and seed -> same report numbers)
    :return: the path of report.md
    :raises ValueError: if the dir holds no store, or reps <= 0
    """
    if reps <= 0:
        raise ValueError(f"reps must be > 0, got {reps}")
    out_dir = Path(out_dir)
    with ResultsStore.in_dir(out_dir, readonly=True) as store:
        runs, records = load_results(store)
        counts = store.counts()
        failed = store.runs("failed")
        sweep_json = store.get_meta("sweep_json") or "{}"
        versions = json.loads(store.get_meta("versions") or "{}")
    figures = out_dir / FIGURES_DIR
    figures.mkdir(parents=True, exist_ok=True)
    lines = [
        "# Sweep report",
        "",
        f"Generated {utc_now()} from `{out_dir / 'results.sqlite'}`. Runs: "
        + ", ".join(f"{n} {status}" for status, n in counts.items())
        + ".",
        "",
    ]
    if runs.empty:
        lines += ["No run is complete yet: nothing to report.", ""]
    else:
        lines += _results_sections(runs, records, figures, reps, seed)
    if failed:
        lines += ["## Failed runs", ""]
        rows = [[f"`{r['run_id']}`", r["error"].strip().splitlines()[-1]] for r in failed]
        lines += [*_markdown_table(["run", "error"], rows), ""]
    lines += ["## Configuration", "", "```json", json.dumps(json.loads(sweep_json), indent=2)]
    lines += ["```", "", "## Package versions", ""]
    lines += _markdown_table(["package", "version"], [[k, v] for k, v in versions.items()])
    path = out_dir / REPORT_NAME
    path.write_text("\n".join(lines) + "\n")
    return path


def _results_sections(
    runs: pd.DataFrame, records: pd.DataFrame, figures: Path, reps: int, seed: int
) -> list[str]:
    noises = list(dict.fromkeys(runs["noise"]))
    scores = final_scores(records)
    table = env_table(scores, noises, reps, seed)
    suites = {
        suite: list(dict.fromkeys(group["env"]))
        for suite, group in runs.groupby("suite", sort=False)
    }
    lines = [
        "## Per environment",
        "",
        "Final return: the deterministic policy's mean evaluation return at the last evaluation."
        " Success: the success rate there. MSJ: the mean squared jerk of the executed actions of"
        f" the training rollouts. IQM over runs, [95% stratified-bootstrap CI] ({reps} reps).",
        "",
    ]
    for suite, envs in suites.items():
        lines += [f"### {suite}", ""]
        rows = []
        for env in envs:
            for noise, metrics in table[env].items():
                rows.append(
                    [
                        env,
                        noise,
                        str(metrics["return"].runs),
                        str(metrics["return"]),
                        str(metrics["success"]),
                        str(metrics["msj"]),
                    ]
                )
        header = ["env", "noise", "runs", "final return", "success", "MSJ"]
        lines += [*_markdown_table(header, rows), ""]
        for page, page_envs in enumerate(_pages(envs), start=1):
            curve = f"curves_{_slug(suite)}_{page}.png"
            msj = f"msj_{_slug(suite)}_{page}.png"
            plot_curves(records, page_envs, noises, figures / curve, reps, seed)
            plot_msj(table, page_envs, noises, figures / msj)
            lines += [
                f"![learning curves, {suite} {page}]({FIGURES_DIR}/{curve})",
                "",
                f"![mean squared jerk, {suite} {page}]({FIGURES_DIR}/{msj})",
                "",
            ]
    lines += _training_successes_section(training_successes(records, scores, noises))
    lines += _normalized_section(table, noises, suites, figures)
    return lines


def _training_successes_section(successes: pd.DataFrame) -> list[str]:
    if successes.empty:
        return []
    header = [
        "env",
        "noise",
        "runs",
        "training episodes",
        "succeeded",
        "runs with a success",
        "final success by seed",
    ]
    rows = [
        [
            row.env,
            row.noise,
            str(row.runs),
            str(row.episodes),
            str(row.successes),
            f"{row.runs_found}/{row.runs}",
            row.final_by_seed,
        ]
        for row in successes.itertuples()
    ]
    return [
        "## Success during training",
        "",
        "The training episodes that ended, summed over runs, and how many of them succeeded"
        " (`is_success`): whether the noise found the goal at all. Final success by seed: the"
        " deterministic policy's success rate at the last evaluation, seeds in ascending order.",
        "",
        *_markdown_table(header, rows),
        "",
    ]


def _normalized_section(
    table: dict[str, dict[str, dict[str, Estimate]]],
    noises: list[str],
    suites: dict[str, list[str]],
    figures: Path,
) -> list[str]:
    normalised = normalized_scores(table, noises)
    aggregate = [
        env
        for suite, envs in suites.items()
        if suite not in EXCLUDED_FROM_AGGREGATE
        for env in envs
    ]
    overall = {"all environments": list(normalised.index)}
    if aggregate:
        overall = {"suites without mountaincar and mazes": aggregate, **overall}
    plot_normalized(normalised, suites, noises, figures / "normalized_suites.png")
    plot_normalized(normalised, overall, noises, figures / "normalized_overall.png")
    rows = []
    for title, envs in {**suites, **overall}.items():
        mean, se = mean_se(normalised.loc[envs].to_numpy().T, axis=1)
        cells = [
            f"{m:.3f} ± {s:.3f}" if not math.isnan(m) else "n/a"
            for m, s in zip(mean, se, strict=True)
        ]
        rows.append([title, str(len(envs)), *cells])
    return [
        "## Normalised to the best noise",
        "",
        "Each env's IQM final return divided by its best noise's (anchored at the worst noise"
        " instead where returns are negative), then mean ± standard error over the envs of each"
        " suite (figure 8) and over suites (figures 9 and 20).",
        "",
        *_markdown_table(["envs of", "envs", *noises], rows),
        "",
        f"![normalised return per suite]({FIGURES_DIR}/normalized_suites.png)",
        "",
        f"![normalised return overall]({FIGURES_DIR}/normalized_overall.png)",
        "",
    ]
