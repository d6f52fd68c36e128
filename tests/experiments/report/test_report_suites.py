"""Figures 8 and 9 on small synthetic stores: per-task sign tests, the normalised aggregate."""

import json

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from perlin_rl.cli import main
from perlin_rl.experiments.report.stores import StoreSet, load_stores
from perlin_rl.experiments.report.suites import (
    FIGURE8_NAME,
    FIGURE9_NAME,
    FIGURE9_PNG,
    OVER_SUITES,
    engine_return_tests,
    ordered_scores,
    pair_tests,
    suite_aggregate,
    task_estimates,
    write_figure8,
    write_figure9,
)
from perlin_rl.experiments.store.results_store import EvalRecord, ResultsStore

SEEDS = range(5)
# Final return by task and noise (seed s adds s / 10, so the IQM is the value + 0.2). On dmc/a
# perlin beats white on every seed; pink runs dmc/a only, and ties perlin on seed 2.
RETURNS = {
    ("dmc", "dmc/a"): {"perlin": 10.0, "white": 5.0, "pink": 9.8},
    ("dmc", "dmc/b"): {"perlin": 2.0, "white": 4.0},
    ("mujocomaze", "mujocomaze/x"): {"perlin": 3.0, "white": 3.0},
    ("mountaincar", "MountainCarContinuous-v0"): {"perlin": -0.2, "white": 90.0},
}


def final(env: str, noise: str, seed: int) -> float:
    suite = {task: suite for suite, task in RETURNS}[env]
    value = RETURNS[(suite, env)][noise] + seed / 10
    return 10.2 if (env, noise, seed) == ("dmc/a", "pink", 2) else value


def fill(
    store: ResultsStore,
    suites: tuple[str, ...],
    arms: dict[str, tuple[str, dict]] | None = None,
    shift: float = 0.0,
) -> None:
    """Add and complete the runs of RETURNS' tasks of `suites`, every seed of SEEDS.

    `arms` renames noises (name -> the RETURNS noise whose returns it gets, its noise_kwargs),
    `shift` is added to every final return.
    """
    arms = arms or {noise: (noise, {}) for noise in ("perlin", "white", "pink")}
    rows = [
        {
            "run_id": f"{env}:{name}:{seed}",
            "env": env,
            "suite": suite,
            "noise": name,
            "seed": seed,
            "config_json": json.dumps(
                {"config": {"noise": {"kind": kind}}, "noise_kwargs": params}
            ),
            "config_hash": "h",
        }
        for (suite, env), noises in RETURNS.items()
        if suite in suites
        for name, (kind, params) in arms.items()
        if kind in noises
        for seed in SEEDS
    ]
    store.add_runs(rows)
    for row in rows:
        kind = arms[row["noise"]][0]
        value = final(row["env"], kind, row["seed"]) + shift
        records = [
            EvalRecord(0, "eval", 0.0, 0.0, 0.0, None, 0.1, 5),
            EvalRecord(100, "eval", value, 0.0, value, None, 0.1, 5),
            EvalRecord(100, "train", value, 0.0, None, None, 0.2, 3),
        ]
        store.start(row["run_id"])
        store.complete(row["run_id"], records, wall_time=1.0)


@pytest.fixture(scope="module")
def stores(tmp_path_factory):
    root = tmp_path_factory.mktemp("suites")
    for name, suites in {"dmc": ("dmc",), "rest": ("mujocomaze", "mountaincar")}.items():
        with ResultsStore.in_dir(root / name) as store:
            store.set_meta({"engine": "jax"})
            if name == "dmc":
                store.set_meta({"physics": json.dumps({"dmc/a": "port X", "dmc/b": "port X"})})
            fill(store, suites)
    # Another engine's runs of dmc: perlin under another name, 3 above; white with other
    # parameters, so unmatched; pink as it is.
    arms = {"perlin-sb3": ("perlin", {}), "white": ("white", {"scale": 2}), "pink": ("pink", {})}
    with ResultsStore.in_dir(root / "sb3") as store:
        fill(store, ("dmc",), arms, shift=3.0)
    return [root / "dmc", root / "rest"]


def test_task_estimates_are_iqms_over_seeds(stores):
    scores = ordered_scores(load_stores(stores))
    estimates = task_estimates(scores, reps=50, seed=0).set_index(["env", "noise"])
    assert len(estimates) == 9
    perlin = estimates.loc[("dmc/a", "perlin"), "estimate"]
    assert perlin.value == pytest.approx(10.2) and perlin.runs == 5
    assert perlin.low <= perlin.value <= perlin.high
    assert estimates.loc[("dmc/b", "white"), "steps"] == (100, 100)


def test_pairs_of_noises_are_sign_tested_per_task_with_holm(stores):
    tests = pair_tests(ordered_scores(load_stores(stores)))
    dmc_a = tests[tests["env"] == "dmc/a"].set_index(["first", "second"])
    assert list(dmc_a.index) == [("perlin", "white"), ("perlin", "pink"), ("white", "pink")]
    row = dmc_a.loc[("perlin", "white")]
    assert (row["seeds"], row["first_wins"], row["second_wins"], row["ties"]) == (5, 5, 0, 0)
    assert row["p"] == pytest.approx(0.0625)
    # pink is 0.2 below perlin on every seed but seed 2, where it ties: 4 to 0 and a tie.
    row = dmc_a.loc[("perlin", "pink")]
    assert (row["first_wins"], row["second_wins"], row["ties"]) == (4, 0, 1)
    assert row["p"] == pytest.approx(0.125)
    # Holm over the 3 pairs of dmc/a (p 0.0625, 0.125, 0.0625): 0.0625 * 3, then monotone.
    assert dmc_a["holm"].to_numpy() == pytest.approx([0.1875, 0.1875, 0.1875])
    one_pair = tests[tests["env"] == "dmc/b"]
    assert len(one_pair) == 1 and one_pair["holm"].iloc[0] == pytest.approx(one_pair["p"].iloc[0])
    tie = tests[tests["env"] == "mujocomaze/x"].iloc[0]
    assert (tie["first_wins"], tie["second_wins"], tie["ties"], tie["p"]) == (0, 0, 5, 1.0)


def test_the_aggregate_normalises_per_task_then_averages_suites(stores):
    scores = ordered_scores(load_stores(stores))
    normalised, aggregate = suite_aggregate(scores)
    best = {env: max(v.values()) + 0.2 for (_, env), v in RETURNS.items()}
    assert normalised.loc["dmc/a", "white"] == pytest.approx(5.2 / best["dmc/a"])
    assert normalised.loc["dmc/b", "perlin"] == pytest.approx(2.2 / 4.2)
    assert np.isnan(normalised.loc["dmc/b", "pink"])
    assert normalised.loc["mujocomaze/x", ["perlin", "white"]].tolist() == [1.0, 1.0]
    dmc = aggregate.loc["dmc"]
    perlin_dmc = np.mean([1.0, 2.2 / 4.2])
    assert dmc["count"] == 2 and dmc["perlin"] == pytest.approx(perlin_dmc)
    assert dmc["perlin se"] == pytest.approx(np.std([1.0, 2.2 / 4.2], ddof=1) / np.sqrt(2))
    assert dmc["pink n"] == 1
    # Over suites: dmc and mujocomaze, mountaincar left out as in the paper's figure 9.
    over = aggregate.loc[OVER_SUITES]
    assert over["count"] == 2
    assert over["perlin"] == pytest.approx(np.mean([perlin_dmc, 1.0]))
    assert over["perlin se"] == pytest.approx(np.std([perlin_dmc, 1.0], ddof=1) / np.sqrt(2))
    assert "mountaincar" in aggregate.index


def test_write_figures_8_and_9_and_the_cli(stores, tmp_path, capsys):
    path = write_figure8(stores, to=tmp_path, reps=50)
    text = path.read_text()
    assert path.name == FIGURE8_NAME
    assert "(engine: jax). Physics: port X (`dmc/a`, `dmc/b`).\n" in text
    assert "## dmc" in text and "## mujocomaze" in text
    assert "| dmc/a | perlin vs white | 5 | 5:0 | 0 | 0.062 | 0.19 |" in text
    path = write_figure9(stores, to=tmp_path)
    text = path.read_text()
    assert path.name == FIGURE9_NAME and (tmp_path / "figures" / FIGURE9_PNG).stat().st_size
    assert "| mountaincar (not in the aggregate) | 1 | 0.000 ± n/a | 1.000 ± n/a | n/a |" in text
    assert "| dmc | 2 |" in text and "(of 1)" in text
    assert f"| {OVER_SUITES} | 2 |" in text
    # Tasks and noises in the order the sweeps planned them.
    assert "| suite | tasks (suites) | perlin | white | pink |" in text
    tasks = [line.split(" | ")[0] for line in text.splitlines() if line.startswith("| dmc/")]
    assert tasks == ["| dmc/a", "| dmc/b"]
    out = tmp_path / "cli"
    assert main(["report", *map(str, stores), "--figure", "9", "--to", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out / FIGURE9_NAME)
    argv = ["report", *map(str, stores), "--figure", "8", "--reps", "20", "--to", str(out)]
    assert main(argv) == 0
    assert (out / FIGURE8_NAME).exists()


def test_engines_are_compared_by_rank_sums_of_the_same_arms(stores):
    ours, theirs = load_stores(stores), load_stores([stores[0].parent / "sb3"])
    tests = engine_return_tests(ours, theirs, reps=50)
    assert tests[["env", "noise", "other_noise"]].values.tolist() == [
        ["dmc/a", "perlin", "perlin-sb3"],
        ["dmc/a", "pink", "pink"],
        ["dmc/b", "perlin", "perlin-sb3"],
    ]
    row = tests.iloc[0]
    # Every sb3 return is 3 above the same seed's: the samples 10.0-10.4 and 13.0-13.4 are apart.
    assert row["p"] == pytest.approx(2 / 252)
    assert row["estimate"].value == pytest.approx(10.2)
    assert row["other_estimate"].value == pytest.approx(13.2)
    assert not row["overlap"]
    pink = [final("dmc/a", "pink", s) for s in SEEDS]
    expected = stats.mannwhitneyu(pink, np.add(pink, 3.0), alternative="two-sided").pvalue
    assert tests.iloc[1]["p"] == pytest.approx(expected)
    # Holm over the table's 3 tests, all at 2 / 252: 3 times that.
    assert tests["holm"].to_numpy() == pytest.approx([6 / 252] * 3)


def test_figure8_against_another_engine_and_its_refusals(stores, tmp_path, capsys):
    sb3 = stores[0].parent / "sb3"
    text = write_figure8(stores, to=tmp_path, reps=50, against=[sb3]).read_text()
    assert "## Against sb3 (not paired)" in text and f"Against: `{sb3}`." in text
    assert "Holm over the table's 3 tests" in text
    assert "| dmc/a | perlin (perlin-sb3) | 5 | 100 | 10.2 [" in text
    assert "| **no** | 0.0079 | **0.024** |" in text
    argv = ["report", str(stores[0]), "--figure", "8", "--reps", "20", "--to", str(tmp_path)]
    assert main([*argv, "--against", str(sb3)]) == 0
    assert main([*argv, "--against", str(stores[1])]) == 2
    assert "name them among the DIRs instead" in capsys.readouterr().err


def test_the_physics_sentence_groups_envs_by_simulator() -> None:
    physics = {f"dmc/{t}": "envpool" for t in "abcd"} | {"dmc/e": "dm_control"}
    stores = StoreSet((), pd.DataFrame(), pd.DataFrame(), {}, physics)
    assert stores.physics_sentence() == "Physics: envpool (4 envs); dm_control (`dmc/e`)."
    assert StoreSet((), pd.DataFrame(), pd.DataFrame(), {}).physics_sentence() == ""
