"""Figures 8 and 9 from one or more stores: per-task tables with paired tests, the aggregate.

Figure 8: per task and noise the IQM of the final deterministic return with its stratified-
bootstrap CI over seeds, and the exact sign test of every pair of noises on the seeds both
completed, Holm-corrected over the pairs of a task; against another engine's stores, the
rank-sum test of each arm's final returns in the two engines, Holm-corrected over the table.
Figure 9: each task's IQM normalised to its
best noise, mean and SE over a suite's tasks, then over the suites.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from itertools import combinations
from pathlib import Path

import numpy as np
import pandas as pd

from perlin_rl.experiments.report.stores import (
    StoreSet,
    generated_line,
    load_against,
    load_stores,
    markdown_table,
)
from perlin_rl.experiments.report.suites_plot import OVER_SUITES, plot_aggregate
from perlin_rl.experiments.report.tables import Estimate, final_scores
from perlin_rl.experiments.report.writer import EXCLUDED_FROM_AGGREGATE, FIGURES_DIR
from perlin_rl.metrics.statistics import (
    holm,
    iqm,
    iqm_ci,
    mean_se,
    normalize_to_best,
    rank_sum_test,
    sign_test,
)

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
            if not runs.empty:
                rows.append([suite, env, noise, _steps(runs), _estimate(runs, reps, seed)])
    return pd.DataFrame(rows, columns=["suite", "env", "noise", "steps", "estimate"])


def _steps(runs: pd.DataFrame) -> tuple[int, int]:
    return int(runs["timestep"].min()), int(runs["timestep"].max())


def _steps_cell(steps: tuple[int, int]) -> str:
    return f"{steps[0]:,}" if steps[0] == steps[1] else f"{steps[0]:,} to {steps[1]:,}"


def _estimate(runs: pd.DataFrame, reps: int, seed: int) -> Estimate:
    values = runs["final_return"].dropna().to_numpy(dtype=float)
    if not values.size:
        return Estimate(math.nan, math.nan, math.nan, 0)
    return Estimate(*iqm_ci(values, reps=reps, seed=seed), runs=values.size)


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
                _steps_cell(row.steps),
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


def _scores_with_arms(stores: StoreSet) -> pd.DataFrame:
    runs = stores.runs.set_index("run_id")
    scores = ordered_scores(stores)
    ids = scores["run_id"]
    return scores.assign(arm=ids.map(runs["arm"]), env_kwargs=ids.map(runs["env_kwargs"]))


def engine_return_tests(
    stores: StoreSet, against: StoreSet, reps: int = 2000, seed: int = 0
) -> pd.DataFrame:
    """Compare each arm's final returns on each task with another engine's runs of it.

    Arms match by task, env_kwargs, noise kind and resolved parameters (names may differ).
    Nothing is paired across engines: the two-sided rank-sum test of the two samples of final
    deterministic returns, Holm-corrected over every test of the table.

    :param stores: the runs of one engine (`load_stores`)
    :param against: another engine's runs of the same tasks
    :param reps: bootstrap replications of the IQM intervals
    :param seed: the bootstrap seed
    :return: one row per matched task and arm (in the order of `stores`) with columns suite,
        env, noise, other_noise, steps, estimate, other_steps, other_estimate, overlap (the two
        CIs share a point), p and holm
    """
    ours, theirs = _scores_with_arms(stores), _scores_with_arms(against)
    rows = []
    for (suite, env, noise), runs in ours.groupby(["suite", "env", "noise"], sort=False):
        first = runs.iloc[0]
        match = theirs[
            (theirs["env"] == env)
            & (theirs["arm"] == first["arm"])
            & (theirs["env_kwargs"] == first["env_kwargs"])
        ]
        a = runs["final_return"].dropna().to_numpy(dtype=float)
        b = match["final_return"].dropna().to_numpy(dtype=float)
        if not (a.size and b.size):
            continue
        estimate, other = _estimate(runs, reps, seed), _estimate(match, reps, seed)
        overlap = max(estimate.low, other.low) <= min(estimate.high, other.high)
        other_noise = ", ".join(dict.fromkeys(match["noise"]))
        cells = [suite, env, noise, other_noise, _steps(runs), estimate, _steps(match), other]
        rows.append([*cells, bool(overlap), rank_sum_test(a, b)])
    columns = ["suite", "env", "noise", "other_noise", "steps", "estimate", "other_steps"]
    frame = pd.DataFrame(rows, columns=[*columns, "other_estimate", "overlap", "p"])
    frame["holm"] = holm(frame["p"].to_numpy(dtype=float)) if rows else []
    return frame


def engine_lines(stores: StoreSet, against: StoreSet, reps: int = 2000, seed: int = 0) -> list[str]:
    """Return the markdown of `engine_return_tests`: one table over every task.

    :param stores: the runs of one engine
    :param against: another engine's runs of the same tasks
    :param reps: bootstrap replications
    :param seed: the bootstrap seed
    :return: the lines, with their section title
    """
    engine = ", ".join(against.engines) or "the --against stores"
    title = [f"## Against {engine} (not paired)", ""]
    if against.runs.empty:
        return [*title, "No run of the --against stores is complete yet.", ""]
    tests = engine_return_tests(stores, against, reps, seed)
    if tests.empty:
        return [*title, f"No arm of these tasks has runs in {engine}'s stores.", ""]
    rows = [
        [
            str(row.env),
            str(row.noise) if row.noise == row.other_noise else f"{row.noise} ({row.other_noise})",
            str(row.estimate.runs),
            _steps_cell(row.steps),
            str(row.estimate),
            str(row.other_estimate.runs),
            _steps_cell(row.other_steps),
            str(row.other_estimate),
            "yes" if row.overlap else "**no**",
            _p(row.p),
            _p(row.holm, adjusted=True),
        ]
        for row in tests.itertuples()
    ]
    ours = stores.engines[0]
    header = ["task", f"arm ({engine}'s name)", f"{ours} seeds", f"{ours} trained steps"]
    header += [f"{ours} IQM [95% CI]", f"{engine} seeds", f"{engine} trained steps"]
    header += [f"{engine} IQM [95% CI]", "CIs overlap", "rank-sum p", "Holm p"]
    return [
        *title,
        f"Each arm's final returns against {engine}'s runs of the same noise kind and parameters"
        " on the same task: the two-sided Wilcoxon-Mann-Whitney rank-sum test (seeds are not"
        f" paired across engines), Holm over the table's {len(tests)} tests.",
        "",
        *markdown_table(header, rows),
        "",
    ]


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


def _header(title: str, stores: StoreSet, against: StoreSet | None = None) -> list[str]:
    return [f"# {title}", "", generated_line(stores, against, with_engines=True), ""]


def _write(path: Path, lines: list[str]) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


def write_figure8(
    dirs: Sequence[str | Path],
    to: str | Path | None = None,
    reps: int = 2000,
    seed: int = 0,
    against: Sequence[str | Path] = (),
) -> Path:
    """Write figure 8's per-task tables of the stores of one engine to TO/figure8.md.

    :param dirs: output dirs of one engine's suite sweeps (noises paired by seed)
    :param to: the dir to write into (default: the first of `dirs`)
    :param reps: bootstrap replications of every confidence interval
    :param seed: the bootstrap seed (same stores and seed -> same numbers)
    :param against: output dirs of another engine's runs of the same tasks (rank-sum tests)
    :return: the path of figure8.md
    :raises ValueError: see `load_stores` and `load_against`
    """
    if reps <= 0:
        raise ValueError(f"reps must be > 0, got {reps}")
    stores = load_stores(dirs)
    other = load_against(against, stores)
    lines = _header("Figure 8: per task, noises paired by seed", stores, other)
    lines += [
        "Final return: the deterministic policy's mean evaluation return at the last"
        f" evaluation; IQM over seeds, [95% stratified-bootstrap CI] ({reps} reps). Sign test:"
        " of the final returns of two noises on the seeds both completed, ties dropped, exact"
        f" two-sided binomial at 1/2. Bold: below {FAMILY_ALPHA} after Holm's correction over"
        " the pairs of the task.",
        "",
        *figure8_lines(stores, reps, seed),
    ]
    if other is not None and not stores.runs.empty:
        lines += engine_lines(stores, other, reps, seed)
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
