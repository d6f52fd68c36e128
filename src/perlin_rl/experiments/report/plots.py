"""The report's figures: learning curves, mean squared jerk and normalised-return bars.

Drawn with matplotlib's object API (no pyplot state), one PNG per page of panels.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import EngFormatter

from perlin_rl.experiments.report.tables import EnvTable
from perlin_rl.metrics.statistics import iqm_curve_ci, mean_se

PANELS_PER_PAGE = 12
_COLUMNS = 4


def _colors(noises: list[str]) -> dict[str, tuple]:
    cmap = colormaps["tab10"]
    return {noise: cmap(i % 10) for i, noise in enumerate(noises)}


def pages(items: list[str]) -> list[list[str]]:
    """Split the envs of a suite into pages of at most `PANELS_PER_PAGE` panels.

    :param items: the envs
    :return: the pages, in order
    """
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
    table: EnvTable,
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
