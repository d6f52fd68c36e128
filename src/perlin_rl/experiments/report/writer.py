"""The report of an output dir: tables and the paper's figures, computed from its store alone.

Writes DIR/report.md and DIR/figures/*.png: per-env IQM with bootstrap CIs, learning curves,
mean squared jerk, how often training episodes succeeded (for envs with `is_success`), and
per-suite returns normalised to the best noise (figures 8, 9, 20).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from perlin_rl.experiments.report.plots import (
    pages,
    plot_curves,
    plot_msj,
    plot_normalized,
)
from perlin_rl.experiments.report.tables import (
    EnvTable,
    env_table,
    final_scores,
    load_results,
    normalized_scores,
    solve_rates,
    training_successes,
)
from perlin_rl.experiments.store.results_store import ResultsStore, utc_now
from perlin_rl.metrics.statistics import mean_se

REPORT_NAME = "report.md"
FIGURES_DIR = "figures"
# Figure 9 and 20(a) aggregate the benchmark suites without these two exploration tests.
EXCLUDED_FROM_AGGREGATE = ("mountaincar", "mazes")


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
        " Training return: the mean return of the last 100 noisy training episodes (SB3's"
        " `ep_rew_mean`). Success: the deterministic success rate at the last evaluation. MSJ:"
        " the mean squared jerk of the executed actions of the training rollouts. IQM over"
        f" runs, [95% stratified-bootstrap CI] ({reps} reps).",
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
                        str(metrics["train_return"]),
                        str(metrics["success"]),
                        str(metrics["msj"]),
                    ]
                )
        header = ["env", "noise", "runs", "final return", "training return", "success", "MSJ"]
        lines += [*_markdown_table(header, rows), ""]
        for page, page_envs in enumerate(pages(envs), start=1):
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
    lines += _solve_rates_section(solve_rates(scores, noises))
    lines += _training_successes_section(training_successes(records, scores, noises))
    lines += _normalized_section(table, noises, suites, figures)
    return lines


def _solve_rates_section(rates: pd.DataFrame) -> list[str]:
    if rates.empty:
        return []
    lines = [
        "## Solve rates",
        "",
        "Runs whose final return is above the env's gymnasium `reward_threshold`, read both"
        " ways: the deterministic evaluation and the noisy training episodes (see above)."
        " Fraction [Wilson 95% CI].",
        "",
    ]
    rows = [
        [
            str(row.env),
            str(row.noise),
            f"{row.threshold:g}",
            f"{row.solved_eval}/{row.runs} {_rate(row.eval_ci)}",
            f"{row.solved_train}/{row.runs} {_rate(row.train_ci)}",
        ]
        for row in rates.itertuples()
    ]
    header = ["env", "noise", "threshold", "solved (evaluation)", "solved (training episodes)"]
    return [*lines, *_markdown_table(header, rows), ""]


def _rate(interval: tuple[float, float, float]) -> str:
    rate, low, high = interval
    return f"{rate:.2f} [{low:.2f}, {high:.2f}]"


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
    table: EnvTable,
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
        scores = normalised.loc[envs].to_numpy().T
        mean, se = mean_se(scores, axis=1)
        # One env has no standard error: n/a, not a spurious 0.
        counts = np.sum(~np.isnan(scores), axis=1)
        cells = [
            "n/a" if math.isnan(m) else f"{m:.3f} ± {s:.3f}" if n > 1 else f"{m:.3f} ± n/a"
            for m, s, n in zip(mean, se, counts, strict=True)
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
