"""Figure 7's analysis on small synthetic stores: per-arm counts, McNemar by seed, Fisher."""

import json
import re

import pytest
from scipy import stats

from perlin_rl.cli import main
from perlin_rl.experiments.report.paired import (
    FIGURE7_NAME,
    engine_tests,
    maze_outcomes,
    paired_tests,
    write_figure7,
)
from perlin_rl.experiments.report.stores import load_stores
from perlin_rl.experiments.store.results_store import EvalRecord, ResultsStore

ENV = "mazes/MazeStatic-v1"
ARMS = {
    "perlin": ("perlin", {"k_speed": 0.33}),
    "perlin-k0.1": ("perlin", {"k_speed": 0.1}),
    "white": ("white", {}),
}
# Final successes (of 5 episodes) by arm and seed: perlin all 5 on seeds 0-3, perlin-k0.1 at
# the goal in 2 of 5 on seed 0 only, white all 5 everywhere (its seed 5 is not complete).
FINAL = {
    "perlin": [5, 5, 5, 5, 0, 0],
    "perlin-k0.1": [2, 0, 0, 0, 0, 0],
    "white": [5, 5, 5, 5, 5, None],
}


def config_json(noise: str, kind: str, params: dict, env_kwargs: dict | None = None) -> str:
    config = {"env": ENV, "noise": {"kind": kind, "name": noise, "noise_kwargs": {}}}
    if env_kwargs is not None:
        config["env_kwargs"] = env_kwargs
    return json.dumps({"config": config, "noise_kwargs": params})


def add_runs(
    store: ResultsStore,
    finals: dict[str, list[int | None]],
    arms: dict[str, tuple[str, dict]] = ARMS,
    final_step: int = 200,
    env_kwargs: dict | None = None,
) -> None:
    rows = [
        {
            "run_id": f"{ENV}:{noise}:{seed}",
            "env": ENV,
            "suite": "mazes",
            "noise": noise,
            "seed": seed,
            "config_json": config_json(noise, *arms[noise], env_kwargs),
            "config_hash": "h",
        }
        for noise, successes in finals.items()
        for seed in range(len(successes))
    ]
    store.add_runs(rows)
    for row in rows:
        successes = finals[row["noise"]][row["seed"]]
        if successes is None:
            continue
        rate = successes / 5
        # The last period is (100, final_step]: its training episodes are 1 of 2 at the goal
        # and then 2 of 2 on a seed that learnt, none before it.
        learnt = successes > 0
        records = [
            EvalRecord(0, "eval", -0.1, 0.0, -0.1, 0.0, 0.5, 5),
            EvalRecord(100, "eval", -0.1, 0.0, -0.1, 0.0, 0.4, 5),
            EvalRecord(final_step, "eval", rate - 0.1, 0.0, rate, rate, 0.1 * (1 + rate), 5),
            EvalRecord(100, "train", -0.1, 0.0, None, 1.0, 0.3, 4),
            EvalRecord(150, "train", 0.4, 0.5, None, 0.5 if learnt else 0.0, 0.3, 2),
            EvalRecord(final_step, "train", 0.9, 0.0, None, 1.0 if learnt else 0.0, 0.3, 2),
        ]
        store.start(row["run_id"])
        store.complete(row["run_id"], records, wall_time=1.0)


@pytest.fixture(scope="module")
def stores(tmp_path_factory):
    root = tmp_path_factory.mktemp("fig7")
    with ResultsStore.in_dir(root / "jax") as store:
        store.set_meta({"engine": "jax"})
        add_runs(store, FINAL)
    # Another engine's runs of the same arms under other names: matched by kind and params.
    other_arms = {"perlin-sb3": ("perlin", {"k_speed": 0.33}), "pink": ("pink", {})}
    with ResultsStore.in_dir(root / "sb3") as store:
        add_runs(store, {"perlin-sb3": [5, 5], "pink": [5, 0]}, other_arms, final_step=180)
    return root


def test_outcomes_read_the_final_evaluation_and_the_last_period(stores):
    outcomes = maze_outcomes(load_stores([stores / "jax"])).set_index("run_id")
    assert len(outcomes) == 17  # white's seed 5 is not complete
    perlin0 = outcomes.loc[f"{ENV}:perlin:0"]
    assert (perlin0["timestep"], perlin0["successes"], perlin0["episodes"]) == (200, 5, 5)
    assert bool(perlin0["all"]) and bool(perlin0["any"])
    # Only the records after the last-but-one evaluation (100) count: 3 of 4 episodes.
    assert (perlin0["train_episodes"], perlin0["train_successes"]) == (4, 3)
    assert perlin0["train_share"] == pytest.approx(0.75)
    partial = outcomes.loc[f"{ENV}:perlin-k0.1:0"]
    assert not partial["all"] and partial["any"] and partial["successes"] == 2
    failed = outcomes.loc[f"{ENV}:perlin:4"]
    assert not failed["any"] and failed["train_share"] == 0.0
    assert outcomes.loc[f"{ENV}:perlin:0", "arm_label"] == "perlin k_speed=0.33"


def test_pairs_are_tested_on_the_seeds_both_arms_completed(stores):
    outcomes = maze_outcomes(load_stores([stores / "jax"]))
    tests = paired_tests(outcomes, "all").set_index(["first", "second"])
    assert len(tests) == 3
    row = tests.loc[("perlin", "perlin-k0.1")]
    assert (row["seeds"], row["first_only"], row["second_only"]) == (6, 4, 0)
    assert row["p"] == pytest.approx(0.125)
    row = tests.loc[("perlin", "white")]
    assert (row["seeds"], row["first_only"], row["second_only"]) == (5, 0, 1)  # seed 5: white
    assert row["p"] == pytest.approx(1.0)
    row = tests.loc[("perlin-k0.1", "white")]
    assert (row["first_only"], row["second_only"]) == (0, 5)
    assert row["p"] == pytest.approx(0.0625)
    # Holm over the 3 pairs: 0.0625 * 3, 0.125 * 2, then 1.
    assert tests["holm"].to_numpy() == pytest.approx([0.25, 1.0, 0.1875])
    anyone = paired_tests(outcomes, "any").set_index(["first", "second"])
    row = anyone.loc[("perlin", "perlin-k0.1")]
    assert (row["first_only"], row["second_only"], row["p"]) == (3, 0, pytest.approx(0.25))


def test_engines_are_compared_by_noise_kind_and_parameters(stores):
    outcomes = maze_outcomes(load_stores([stores / "jax"]))
    other = maze_outcomes(load_stores([stores / "sb3"]))
    tests = engine_tests(outcomes, other)
    assert tests["noise"].tolist() == ["perlin"]  # pink has no jax arm, the k_speeds differ
    row = tests.iloc[0]
    assert (row["runs"], row["all"], row["other_runs"], row["other_all"]) == (6, 4, 2, 2)
    assert row["other_steps"] == "180"
    expected = stats.fisher_exact([[4, 2], [2, 0]]).pvalue
    assert row["p_all"] == pytest.approx(expected) == row["p_any"]
    # Holm over the table's two tests.
    assert row["holm_all"] == pytest.approx(min(1.0, 2 * expected))


def test_write_figure7_writes_every_table(stores, tmp_path):
    path = write_figure7([stores / "jax"], [stores / "sb3"], to=tmp_path, reps=50)
    assert path == tmp_path / FIGURE7_NAME
    text = path.read_text()
    assert f"## {ENV}" in text
    assert "| perlin | perlin k_speed=0.33 | 6 | 200 | 4/6, 0.67 [" in text
    assert "| white | white | 5 | 200 | 5/5, 1.00 [" in text
    assert "Holm over the 3 pairs" in text
    assert "| perlin vs perlin-k0.1 | 6 | 4:0 | 0.12 | 0.25 |" in text
    assert "### Against sb3 (not paired)" in text
    assert re.search(r"\| perlin \| 4/6 \| 4/6 \| 2 \| 180 \| 2/2 \| 2/2 \|", text)
    assert write_figure7([stores / "jax"], [stores / "sb3"], to=tmp_path, reps=50) == path
    again = path.read_text()
    # Same stores and seed: the same numbers (the generation time aside).
    assert again.split("\n", 3)[3] == text.split("\n", 3)[3]


def test_cli_writes_figure7_and_refuses_what_it_cannot_pair(stores, tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["report", str(stores / "jax"), "--figure", "7", "--reps", "20"]
    assert main([*argv, "--against", str(stores / "sb3"), "--to", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out / FIGURE7_NAME)
    assert main([*argv, "--against", str(stores / "jax"), "--to", str(out)]) == 2
    assert "name them among the DIRs instead" in capsys.readouterr().err
    assert main(["report", str(stores / "jax"), str(stores / "sb3"), "--figure", "7"]) == 2
    assert "2 engines (jax, sb3)" in capsys.readouterr().err
    assert main(["report", str(stores / "jax"), str(stores / "sb3")]) == 2
    assert "choose one of: --figure 7, 8, 9" in capsys.readouterr().err
    assert main(["report", str(stores / "jax"), "--figure", "9", "--against", "x"]) == 2
    assert "--against is for --figure 7 and 8 only, got --figure 9" in capsys.readouterr().err


def test_stores_that_cannot_be_read_as_one_set_are_refused(stores, tmp_path):
    with pytest.raises(ValueError, match="complete in more than one store"):
        load_stores([stores / "jax", stores / "jax"])
    other = {"perlin": ("perlin", {"k_speed": 0.05})}
    with ResultsStore.in_dir(tmp_path / "renamed") as store:
        store.set_meta({"engine": "jax"})
        add_runs(store, {"perlin": [None] * 6 + [5]}, other)
    with pytest.raises(ValueError, match=r"noise 'perlin' of .* is two arms"):
        load_stores([stores / "jax", tmp_path / "renamed"])
    with ResultsStore.in_dir(tmp_path / "contacts") as store:
        store.set_meta({"engine": "jax"})
        add_runs(store, {"pink": [None] * 6 + [5]}, {"pink": ("pink", {})}, env_kwargs={"c": 0})
    with pytest.raises(ValueError, match="differ in env_kwargs"):
        load_stores([stores / "jax", tmp_path / "contacts"])
    with pytest.raises(ValueError, match="no output dir"):
        load_stores([])


def test_an_env_without_a_success_signal_is_refused(tmp_path):
    with ResultsStore.in_dir(tmp_path) as store:
        store.add_runs(
            [
                {
                    "run_id": "MountainCarContinuous-v0:white:0",
                    "env": "MountainCarContinuous-v0",
                    "suite": "mountaincar",
                    "noise": "white",
                    "seed": 0,
                    "config_json": "{}",
                    "config_hash": "h",
                }
            ]
        )
        store.start("MountainCarContinuous-v0:white:0")
        record = EvalRecord(100, "eval", 1.0, 0.0, 1.0, None, 0.1, 5)
        store.complete("MountainCarContinuous-v0:white:0", [record], wall_time=1.0)
    with pytest.raises(ValueError, match="records no success rate"):
        maze_outcomes(load_stores([tmp_path]))
