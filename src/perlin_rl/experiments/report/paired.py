"""Figure 7's analysis: per arm success on a maze, arms paired by seed, engines compared.

The pre-registered tests of docs/results.md ("Figure 7 on the real mazes"): exact McNemar tests
of every pair of arms on the seeds both completed, Holm-corrected over the pairs of a maze, on
"all episodes at the goal" (primary) and "any" (secondary); Fisher's exact test of each arm
against the same arm of another engine, Holm-corrected within that table.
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
from perlin_rl.experiments.report.tables import Estimate
from perlin_rl.metrics.statistics import fisher_exact, holm, iqm_ci, mcnemar_exact, solve_rate_ci

FIGURE7_NAME = "figure7.md"
# The criteria of a run's final deterministic evaluation: the primary one first.
CRITERIA = {"all": "all episodes at the goal", "any": "any episode at the goal"}
FAMILY_ALPHA = 0.05


def _period_starts(evals: pd.DataFrame) -> pd.Series:
    # The last evaluation period of a run starts after its last-but-one evaluation.
    steps = evals.groupby("run_id")["timestep"]
    return steps.agg(lambda t: t.iloc[-2] if len(t) > 1 else -1)


def maze_outcomes(stores: StoreSet) -> pd.DataFrame:
    """One row per run: its final evaluation's successes and its last period's training.

    :param stores: the runs and records of `load_stores`
    :return: columns run_id, env, noise, seed, arm, arm_label, timestep (of the final
        evaluation), episodes, successes, all, any (booleans), final_return, msj (the noisy
        evaluation episodes' mean squared jerk), train_episodes, train_successes and
        train_share (the training episodes that ended in the last evaluation period, those
        at the goal, and their share; NaN where none ended)
    :raises ValueError: a run whose final evaluation records no success rate
    """
    records = stores.records
    evals = records[records["kind"] == "eval"].sort_values(["run_id", "timestep"])
    last = evals.groupby("run_id").tail(1).set_index("run_id")
    missing = last[last["success_rate"].isna()]
    if not missing.empty:
        raise ValueError(
            f"run {missing.index[0]!r} records no success rate (is_success) at its final "
            "evaluation; the figure-7 analysis takes envs that report one (the mazes)"
        )
    starts = _period_starts(evals)
    train = records[(records["kind"] == "train") & records["success_rate"].notna()]
    window = train.merge(starts.rename("start"), left_on="run_id", right_index=True)
    window = window.merge(last["timestep"].rename("end"), left_on="run_id", right_index=True)
    window = window[(window["timestep"] > window["start"]) & (window["timestep"] <= window["end"])]
    window = window.assign(hits=(window["success_rate"] * window["episodes"]).round())
    period = window.groupby("run_id")[["episodes", "hits"]].sum()
    runs = stores.runs.set_index("run_id")
    frame = runs.loc[last.index, ["env", "noise", "seed", "arm", "arm_label"]].copy()
    frame["timestep"] = last["timestep"]
    frame["episodes"] = last["episodes"].astype(int)
    frame["successes"] = (last["success_rate"] * last["episodes"]).round().astype(int)
    frame["all"] = frame["successes"] == frame["episodes"]
    frame["any"] = frame["successes"] > 0
    frame["final_return"] = last["return_mean"]
    frame["msj"] = last["msj"]
    frame["train_episodes"] = period["episodes"].reindex(frame.index).fillna(0).astype(int)
    frame["train_successes"] = period["hits"].reindex(frame.index).fillna(0).astype(int)
    with np.errstate(invalid="ignore", divide="ignore"):
        share = frame["train_successes"] / frame["train_episodes"].replace(0, np.nan)
    frame["train_share"] = share
    order = {run_id: i for i, run_id in enumerate(stores.runs["run_id"])}
    frame = frame.reset_index()
    return frame.sort_values("run_id", key=lambda ids: ids.map(order)).reset_index(drop=True)


def _estimate(values: pd.Series, reps: int, seed: int) -> Estimate:
    values = values.dropna().to_numpy(dtype=float)
    if values.size == 0:
        return Estimate(math.nan, math.nan, math.nan, 0)
    return Estimate(*iqm_ci(values, reps=reps, seed=seed), runs=values.size)


def _rate(count: int, runs: int) -> str:
    rate, low, high = solve_rate_ci(count, runs)
    return f"{count}/{runs}, {rate:.2f} [{low:.2f}, {high:.2f}]"


def _steps(values: pd.Series) -> str:
    low, high = int(values.min()), int(values.max())
    return f"{low:,}" if low == high else f"{low:,} to {high:,}"


def _p(value: float) -> str:
    if math.isnan(value):
        return "n/a"
    return f"{value:.2g}"


def _adjusted(value: float) -> str:
    text = _p(value)
    return f"**{text}**" if value < FAMILY_ALPHA else text


def arm_rows(outcomes: pd.DataFrame, reps: int, seed: int) -> list[list[str]]:
    """Return the per-arm table of one maze: runs, both criteria, training, return, jerk.

    :param outcomes: the rows of `maze_outcomes` of one env
    :param reps: bootstrap replications of the IQM intervals
    :param seed: the bootstrap seed
    :return: one row of cells per arm, arms in the order of the stores
    """
    rows = []
    for noise, group in outcomes.groupby("noise", sort=False):
        runs = len(group)
        rows.append(
            [
                str(noise),
                group["arm_label"].iloc[0],
                str(runs),
                _steps(group["timestep"]),
                _rate(int(group["all"].sum()), runs),
                _rate(int(group["any"].sum()), runs),
                f"{group['train_share'].mean():.3f}",
                f"{int((group['train_successes'] > 0).sum())}/{runs}",
                str(_estimate(group["final_return"], reps, seed)),
                str(_estimate(group["msj"], reps, seed)),
            ]
        )
    return rows


def paired_tests(outcomes: pd.DataFrame, criterion: str) -> pd.DataFrame:
    """Exact McNemar tests of every pair of arms of one maze, on the seeds both completed.

    :param outcomes: the rows of `maze_outcomes` of one env
    :param criterion: "all" or "any"
    :return: one row per pair (arms in store order) with columns first, second, seeds,
        first_only, second_only, p and holm (Holm over the pairs with a common seed)
    """
    by_seed = outcomes.pivot_table(index="seed", columns="noise", values=criterion, aggfunc="first")
    arms = list(dict.fromkeys(outcomes["noise"]))
    rows = []
    for first, second in combinations(arms, 2):
        both = by_seed[[first, second]].dropna()
        if both.empty:
            rows.append([first, second, 0, 0, 0, math.nan])
            continue
        only_first, only_second, p = mcnemar_exact(
            both[first].to_numpy(dtype=bool), both[second].to_numpy(dtype=bool)
        )
        rows.append([first, second, len(both), only_first, only_second, p])
    columns = ["first", "second", "seeds", "first_only", "second_only", "p"]
    frame = pd.DataFrame(rows, columns=columns)
    frame["holm"] = holm(frame["p"].to_numpy(dtype=float)) if rows else []
    return frame


def engine_tests(outcomes: pd.DataFrame, other: pd.DataFrame) -> pd.DataFrame:
    """Fisher's exact tests of each arm of one maze against the same arm of another engine.

    Arms match by noise kind and resolved parameters; the family of Holm's correction is the
    table's every test (both criteria of every matched arm).

    :param outcomes: the rows of `maze_outcomes` of one env
    :param other: the rows of `maze_outcomes` of the other engine's runs of the same env and
        env_kwargs
    :return: one row per matched arm with columns noise, runs, all, any, other_runs,
        other_steps, other_all, other_any, p_all, p_any, holm_all, holm_any
    """
    rows = []
    for noise, group in outcomes.groupby("noise", sort=False):
        match = other[other["arm"] == group["arm"].iloc[0]]
        if match.empty:
            continue
        counts = {c: (int(group[c].sum()), int(match[c].sum())) for c in CRITERIA}
        rows.append(
            {
                "noise": noise,
                "runs": len(group),
                "other_runs": len(match),
                "other_steps": _steps(match["timestep"]),
                **{c: counts[c][0] for c in CRITERIA},
                **{f"other_{c}": counts[c][1] for c in CRITERIA},
                **{
                    f"p_{c}": fisher_exact(counts[c][0], len(group), counts[c][1], len(match))
                    for c in CRITERIA
                },
            }
        )
    frame = pd.DataFrame(rows)
    if frame.empty:
        return frame
    adjusted = holm(np.concatenate([frame[f"p_{c}"].to_numpy() for c in CRITERIA]))
    for i, criterion in enumerate(CRITERIA):
        frame[f"holm_{criterion}"] = adjusted[i * len(frame) : (i + 1) * len(frame)]
    return frame


def _paired_section(outcomes: pd.DataFrame, criterion: str, role: str) -> list[str]:
    tests = paired_tests(outcomes, criterion)
    family = int(tests["p"].notna().sum())
    rows = [
        [
            f"{row.first} vs {row.second}",
            str(row.seeds),
            f"{row.first_only}:{row.second_only}",
            _p(row.p),
            _adjusted(row.holm),
        ]
        for row in tests.itertuples()
    ]
    header = ["pair", "seeds in both", "discordant seeds (first only : second only)", "exact p"]
    return [
        f"#### {role}: {CRITERIA[criterion]}, Holm over the {family} pairs",
        "",
        *markdown_table([*header, "Holm p"], rows),
        "",
    ]


def _engine_section(outcomes: pd.DataFrame, other: pd.DataFrame, engine: str) -> list[str]:
    tests = engine_tests(outcomes, other)
    if tests.empty:
        return [f"No arm of this maze has {engine} runs in the --against stores.", ""]
    rows = [
        [
            str(row.noise),
            f"{row.all}/{row.runs}",
            f"{row.any}/{row.runs}",
            str(row.other_runs),
            row.other_steps,
            f"{row.other_all}/{row.other_runs}",
            f"{row.other_any}/{row.other_runs}",
            _p(row.p_all),
            _p(row.p_any),
            _adjusted(row.holm_all),
            _adjusted(row.holm_any),
        ]
        for row in tests.itertuples()
    ]
    header = ["arm", "all", "any", f"{engine} seeds", f"{engine} trained steps"]
    header += [f"{engine}: all", f"{engine}: any", "Fisher p, all", "Fisher p, any"]
    return [
        f"Fisher's exact test (two-sided) of each arm against {engine}'s runs of the same noise"
        f" kind and parameters; Holm over the table's {2 * len(tests)} tests. Seeds are not"
        " paired across engines.",
        "",
        *markdown_table([*header, "Holm p, all", "Holm p, any"], rows),
        "",
    ]


def figure7_lines(
    stores: StoreSet, against: StoreSet | None, reps: int = 2000, seed: int = 0
) -> list[str]:
    """Return the markdown of figure 7's analysis: per maze the arm table and the tests.

    :param stores: the runs of one engine (`load_stores`)
    :param against: another engine's runs of the same mazes, for Fisher's tests; None: none
    :param reps: bootstrap replications of the IQM intervals
    :param seed: the bootstrap seed
    :return: the lines, without the title
    """
    if stores.runs.empty:
        return ["No run is complete yet: nothing to report.", ""]
    outcomes = maze_outcomes(stores)
    other = None if against is None or against.runs.empty else maze_outcomes(against)
    header = ["arm", "noise", "seeds", "trained steps", "final policy: all episodes at the goal"]
    header += ["any episode", "training episodes at the goal, last period: mean share"]
    header += ["seeds with a training success in it", "final return IQM [95% CI]"]
    header += ["MSJ (noisy evaluation) IQM [95% CI]"]
    lines = []
    for env, group in outcomes.groupby("env", sort=False):
        env_kwargs = stores.runs.loc[stores.runs["env"] == env, "env_kwargs"].iloc[0]
        lines += [f"## {env}", "", f"env_kwargs: `{env_kwargs}`.", ""]
        lines += [*markdown_table(header, arm_rows(group, reps, seed)), ""]
        lines += [f"### Paired by seed ({stores.engines[0]}): exact McNemar tests", ""]
        lines += _paired_section(group, "all", "Primary")
        lines += _paired_section(group, "any", "Secondary")
        if other is not None:
            kwargs = against.runs.set_index("run_id")["env_kwargs"]
            same = other[(other["env"] == env) & (other["run_id"].map(kwargs) == env_kwargs)]
            engine = ", ".join(against.engines)
            lines += [f"### Against {engine} (not paired)", ""]
            lines += _engine_section(group, same, engine)
    return lines


def write_figure7(
    dirs: Sequence[str | Path],
    against: Sequence[str | Path] = (),
    to: str | Path | None = None,
    reps: int = 2000,
    seed: int = 0,
) -> Path:
    """Write figure 7's analysis of the stores of one engine to TO/figure7.md.

    :param dirs: output dirs of one engine's maze sweeps (their arms are paired by seed)
    :param against: output dirs of another engine's runs of the same mazes (Fisher's tests)
    :param to: the dir to write into (default: the first of `dirs`)
    :param reps: bootstrap replications of every confidence interval
    :param seed: the bootstrap seed (same stores and seed -> same numbers)
    :return: the path of figure7.md
    :raises ValueError: see `load_stores`; `against` of the same engine as `dirs`
    """
    if reps <= 0:
        raise ValueError(f"reps must be > 0, got {reps}")
    stores = load_stores(dirs)
    other = load_against(against, stores)
    lines = [
        "# Figure 7: the mazes, arms paired by seed",
        "",
        generated_line(stores, other, with_engines=False),
        "",
        "Per run, the final deterministic evaluation (its last): the policy at the goal in all"
        " of its episodes (the primary criterion of docs/results.md) or in any. Training: the"
        " noisy training episodes that ended in the last evaluation period. IQM over seeds,"
        f" [95% stratified-bootstrap CI] ({reps} reps); rates with Wilson 95% CIs. McNemar:"
        " the exact two-sided binomial test at 1/2 on the discordant seeds. Bold: below"
        f" {FAMILY_ALPHA} after Holm's correction.",
        "",
        *figure7_lines(stores, other, reps, seed),
    ]
    path = Path(to if to is not None else dirs[0]) / FIGURE7_NAME
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path
