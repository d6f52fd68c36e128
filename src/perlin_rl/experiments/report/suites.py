"""Figures 8 and 9 from one or more stores: per-task tables with paired tests, the aggregate.

Figure 8: per task and noise the IQM of the final deterministic return with its stratified-
bootstrap CI over seeds, and the exact sign test of every pair of noises on the seeds both
completed, Holm-corrected over the pairs of a task. Figure 9: each task's IQM normalised to its
best noise, mean and SE over a suite's tasks, then over the suites.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from itertools import combinations
from pathlib import Path

import numpy as np
import pandas as pd

from perlin_rl.experiments.report.stores import StoreSet, load_stores, markdown_table
from perlin_rl.experiments.report.suites_plot import OVER_SUITES, plot_aggregate
from perlin_rl.experiments.report.tables import Estimate, final_scores
from perlin_rl.experiments.report.writer import EXCLUDED_FROM_AGGREGATE, FIGURES_DIR
from perlin_rl.experiments.store.results_store import utc_now
from perlin_rl.metrics.statistics import holm, iqm, iqm_ci, mean_se, normalize_to_best, sign_test

FIGURE8_NAME = "figure8.md"
FIGURE9_NAME = "figure9.md"
FIGURE9_PNG = "figure9.png"
FAMILY_ALPHA = 0.05


def ordered_scores(stores: StoreSet) -> pd.DataFrame:
    """Return the rows of `final_scores`, one per run, in the stores' planning order.

    :param stores: the runs of `load_stores`
    :return: the scores; tasks and noises appear in the order the sweeps planned them
    """
    order = {run_id: i for i, run_id in enumerate(stores.runs["run_id"])}
    scores = final_scores(stores.records)
    return scores.sort_values("run_id", key=lambda ids: ids.map(order)).reset_index(drop=True)


def _noises(scores: pd.DataFrame) -> list[str]:
    return list(dict.fromkeys(scores["noise"]))


def _p(value: float, adjusted: bool = False) -> str:
    text = "n/a" if math.isnan(value) else f"{value:.2g}"
    return f"**{text}**" if adjusted and value < FAMILY_ALPHA else text


def task_estimates(scores: pd.DataFrame, reps: int, seed: int) -> pd.DataFrame:
    """IQM and CI of the final deterministic return per task and noise.

    :param scores: the rows of `final_scores`
    :param reps: bootstrap replications
    :param seed: the bootstrap seed
    :return: one row per task and noise (tasks and noises in store order) with columns suite,
        env, noise, steps (the final evaluation's timestep, min and max) and estimate
    """
    rows = []
    for (suite, env), group in scores.groupby(["suite", "env"], sort=False):
        for noise in _noises(scores):
            runs = group[group["noise"] == noise]
            if runs.empty:
                continue
            values = runs["final_return"].dropna().to_numpy(dtype=float)
            estimate = (
                Estimate(*iqm_ci(values, reps=reps, seed=seed), runs=values.size)
                if values.size
                else Estimate(math.nan, math.nan, math.nan, 0)
            )
            steps = (int(runs["timestep"].min()), int(runs["timestep"].max()))
            rows.append([suite, env, noise, steps, estimate])
    return pd.DataFrame(rows, columns=["suite", "env", "noise", "steps", "estimate"])


def pair_tests(scores: pd.DataFrame) -> pd.DataFrame:
    """Sign-test the final returns of every pair of noises per task, paired by seed.

    :param scores: the rows of `final_scores`
    :return: one row per task and pair with columns env, first, second, seeds (in both),
        first_wins, second_wins, ties, p and holm (Holm over the task's pairs)
    """
    frames = []
    for env, group in scores.groupby("env", sort=False):
        by_seed = group.pivot_table(index="seed", columns="noise", values="final_return")
        noises = [n for n in _noises(scores) if n in by_seed.columns]
        rows = []
        for first, second in combinations(noises, 2):
            both = by_seed[[first, second]].dropna()
            if both.empty:
                rows.append([env, first, second, 0, 0, 0, 0, math.nan])
                continue
            wins, losses, p = sign_test(both[first].to_numpy(), both[second].to_numpy())
            ties = len(both) - wins - losses
            rows.append([env, first, second, len(both), wins, losses, ties, p])
        columns = ["env", "first", "second", "seeds", "first_wins", "second_wins", "ties", "p"]
        frame = pd.DataFrame(rows, columns=columns)
        frame["holm"] = holm(frame["p"].to_numpy(dtype=float)) if rows else []
        frames.append(frame)
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def figure8_lines(stores: StoreSet, reps: int = 2000, seed: int = 0) -> list[str]:
    """Return the markdown of figure 8's per-task tables, one section per suite.

    :param stores: the runs of `load_stores`
    :param reps: bootstrap replications
    :param seed: the bootstrap seed
    :return: the lines, without the title
    """
    if stores.runs.empty:
        return ["No run is complete yet: nothing to report.", ""]
    scores = ordered_scores(stores)
    estimates = task_estimates(scores, reps, seed)
    tests = pair_tests(scores)
    lines = []
    for suite, group in estimates.groupby("suite", sort=False):
        rows = [
            [
                str(row.env),
                str(row.noise),
                str(row.estimate.runs),
                f"{row.steps[0]:,}"
                if row.steps[0] == row.steps[1]
                else f"{row.steps[0]:,} to {row.steps[1]:,}",
                str(row.estimate),
            ]
            for row in group.itertuples()
        ]
        header = ["task", "noise", "seeds", "trained steps", "final return IQM [95% CI]"]
        lines += [f"## {suite}", "", *markdown_table(header, rows), ""]
        envs = list(dict.fromkeys(group["env"]))
        pairs = tests[tests["env"].isin(envs)]
        rows = [
            [
                str(row.env),
                f"{row.first} vs {row.second}",
                str(row.seeds),
                f"{row.first_wins}:{row.second_wins}",
                str(row.ties),
                _p(row.p),
                _p(row.holm, adjusted=True),
            ]
            for row in pairs.itertuples()
        ]
        header = ["task", "pair", "seeds in both", "first higher : second higher", "ties"]
        lines += [
            f"### {suite}: sign tests by seed, Holm over the pairs of each task",
            "",
            *markdown_table([*header, "exact p", "Holm p"], rows),
            "",
        ]
    return lines


def suite_aggregate(scores: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Figure 9: tasks' IQM final returns normalised to their best noise, then aggregated.

    :param scores: the rows of `final_scores`
    :return: (normalised, aggregate): normalised has one row per task (index env, a column
        suite, one column per noise); aggregate has one row per suite and a last row
        `OVER_SUITES` (index), columns count (of tasks; of suites in the last row), then per
        noise its mean and SE (`<noise>`,
        `<noise> se`): over a suite's tasks, and over the suites' means (the suites of
        `EXCLUDED_FROM_AGGREGATE` are left out of that last row)
    """
    noises = _noises(scores)
    envs = list(dict.fromkeys(scores["env"]))
    suites = scores.drop_duplicates("env").set_index("env")["suite"]
    raw = scores.dropna(subset=["final_return"]).pivot_table(
        index="env", columns="noise", values="final_return", aggfunc=lambda v: float(iqm(v))
    )
    raw = raw.reindex(index=envs, columns=noises)
    normalised = pd.DataFrame(normalize_to_best(raw.to_numpy().T).T, index=envs, columns=noises)
    normalised.insert(0, "suite", suites.reindex(envs).to_numpy())
    rows, means = {}, {}
    for suite, group in normalised.groupby("suite", sort=False):
        values = group[noises].to_numpy().T
        rows[suite] = {"count": len(group), **_cells(noises, values)}
        if suite not in EXCLUDED_FROM_AGGREGATE:
            means[suite] = rows[suite]
    if means:
        values = np.array([[row[n] for row in means.values()] for n in noises])
        rows[OVER_SUITES] = {"count": len(means), **_cells(noises, values)}
    return normalised, pd.DataFrame.from_dict(rows, orient="index")


def _cells(noises: list[str], values: np.ndarray) -> dict[str, float]:
    # values: (noises, tasks or suites), NaN where a noise did not run.
    mean, se = mean_se(values, axis=1)
    present = np.sum(~np.isnan(values), axis=1)
    cells = {}
    for noise, m, s, n in zip(noises, mean, se, present, strict=True):
        cells[noise], cells[f"{noise} se"], cells[f"{noise} n"] = float(m), float(s), int(n)
    return cells


def _mean_se_cell(row: pd.Series, noise: str) -> str:
    mean, se, count = row[noise], row[f"{noise} se"], int(row[f"{noise} n"])
    if count == 0:
        return "n/a"
    # One task (or suite) has no standard error: n/a, not a spurious 0.
    text = f"{mean:.3f} ± {se:.3f}" if count > 1 else f"{mean:.3f} ± n/a"
    return text if count == int(row["count"]) else f"{text} (of {count})"


def figure9_lines(stores: StoreSet, figures: Path) -> list[str]:
    """Return the markdown of figure 9's aggregate, and write its figure into a dir.

    :param stores: the runs of `load_stores`
    :param figures: the dir of the figure (created)
    :return: the lines, without the title
    """
    if stores.runs.empty:
        return ["No run is complete yet: nothing to report.", ""]
    scores = ordered_scores(stores)
    noises = _noises(scores)
    normalised, aggregate = suite_aggregate(scores)
    rows = []
    for name, row in aggregate.iterrows():
        left_out = " (not in the aggregate)" if name in EXCLUDED_FROM_AGGREGATE else ""
        cells = [_mean_se_cell(row, n) for n in noises]
        rows.append([f"{name}{left_out}", str(int(row["count"])), *cells])
    if OVER_SUITES not in aggregate.index:
        rows.append([OVER_SUITES, "0", *("n/a" for _ in noises)])
    figures.mkdir(parents=True, exist_ok=True)
    plot_aggregate(aggregate, noises, figures / FIGURE9_PNG)
    task_rows = [
        [
            str(env),
            str(row["suite"]),
            *("n/a" if math.isnan(row[n]) else f"{row[n]:.3f}" for n in noises),
        ]
        for env, row in normalised.iterrows()
    ]
    excluded = ", ".join(EXCLUDED_FROM_AGGREGATE)
    return [
        "Each task's IQM final return (the deterministic policy's mean return at the last"
        " evaluation, IQM over seeds) divided by its best noise's (anchored at its worst noise"
        " instead where returns are negative); then mean ± SE over the tasks of each suite, and"
        f" over the suites' means in the last row, which leaves out {excluded} as the paper's"
        " figure 9 does.",
        "",
        *markdown_table(["suite", "tasks (suites)", *noises], rows),
        "",
        f"![figure 9: normalised return per suite and over suites]({FIGURES_DIR}/{FIGURE9_PNG})",
        "",
        "## Per task, normalised to the best noise",
        "",
        *markdown_table(["task", "suite", *noises], task_rows),
        "",
    ]


def _header(title: str, stores: StoreSet) -> list[str]:
    counts = "; ".join(
        f"`{d}`: " + ", ".join(f"{n} {status}" for status, n in c.items())
        for d, c in stores.counts.items()
    )
    engines = ", ".join(stores.engines) or "none"
    return [f"# {title}", "", f"Generated {utc_now()} from {counts} (engine: {engines}).", ""]


def _write(path: Path, lines: list[str]) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


def write_figure8(
    dirs: Sequence[str | Path], to: str | Path | None = None, reps: int = 2000, seed: int = 0
) -> Path:
    """Write figure 8's per-task tables of the stores of one engine to TO/figure8.md.

    :param dirs: output dirs of one engine's suite sweeps (noises paired by seed)
    :param to: the dir to write into (default: the first of `dirs`)
    :param reps: bootstrap replications of every confidence interval
    :param seed: the bootstrap seed (same stores and seed -> same numbers)
    :return: the path of figure8.md
    :raises ValueError: see `load_stores`
    """
    if reps <= 0:
        raise ValueError(f"reps must be > 0, got {reps}")
    stores = load_stores(dirs)
    lines = _header("Figure 8: per task, noises paired by seed", stores)
    lines += [
        "Final return: the deterministic policy's mean evaluation return at the last"
        f" evaluation; IQM over seeds, [95% stratified-bootstrap CI] ({reps} reps). Sign test:"
        " of the final returns of two noises on the seeds both completed, ties dropped, exact"
        f" two-sided binomial at 1/2. Bold: below {FAMILY_ALPHA} after Holm's correction over"
        " the pairs of the task.",
        "",
        *figure8_lines(stores, reps, seed),
    ]
    return _write(Path(to if to is not None else dirs[0]) / FIGURE8_NAME, lines)


def write_figure9(dirs: Sequence[str | Path], to: str | Path | None = None) -> Path:
    """Write figure 9's aggregate of one or more stores to TO/figure9.md and its figure.

    :param dirs: output dirs of suite sweeps (any engines: nothing is paired)
    :param to: the dir to write into (default: the first of `dirs`); the figure goes to
        TO/figures/figure9.png
    :return: the path of figure9.md
    :raises ValueError: see `load_stores`
    """
    stores = load_stores(dirs, one_engine=False)
    out = Path(to if to is not None else dirs[0])
    lines = _header("Figure 9: normalised returns per suite and over suites", stores)
    lines += figure9_lines(stores, out / FIGURES_DIR)
    return _write(out / FIGURE9_NAME, lines)
