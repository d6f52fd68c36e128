import json
import re

import numpy as np
import pandas as pd
import pytest

from perlin_rl.experiments.report.tables import final_scores
from perlin_rl.experiments.report.writer import write_report
from perlin_rl.experiments.store.results_store import EvalRecord, ResultsStore
from perlin_rl.metrics.statistics import iqm

ENVS = {"mountaincar/MountainCarContinuous-v0": "mountaincar", "dmc/a": "dmc", "dmc/b": "dmc"}
NOISES = ("perlin", "white", "pink")


def final_return(env: str, noise: str, seed: int) -> float:
    return 10.0 * (NOISES.index(noise) + 1) + seed + len(env)


def fill(store: ResultsStore) -> None:
    store.set_meta(
        {"sweep_json": json.dumps({"seeds": [0, 1, 2]}), "versions": '{"rliable": "1.2.0"}'}
    )
    rows = []
    for env, suite in ENVS.items():
        for noise in NOISES:
            # dmc/b has one seed of pink only: too few for an interval.
            seeds = [0] if (env == "dmc/b" and noise == "pink") else [0, 1, 2]
            rows += [
                {
                    "run_id": f"{env}:{noise}:{s}",
                    "env": env,
                    "suite": suite,
                    "noise": noise,
                    "seed": s,
                    "config_json": "{}",
                    "config_hash": "h",
                }
                for s in seeds
            ]
    rows.append(
        {
            "run_id": "dmc/a:white:9",
            "env": "dmc/a",
            "suite": "dmc",
            "noise": "white",
            "seed": 9,
            "config_json": "{}",
            "config_hash": "h",
        }
    )
    store.add_runs(rows)
    for row in rows[:-1]:
        final = final_return(row["env"], row["noise"], row["seed"])
        records = [
            EvalRecord(t, "eval", final * t / 100, 1.0, final / 2, t / 100, None, 3)
            for t in (0, 50, 100)
        ] + [EvalRecord(t, "train", 1.0, 0.1, None, None, 0.5 + row["seed"], 2) for t in (50, 100)]
        store.start(row["run_id"])
        store.complete(row["run_id"], records, 2.0)
    store.start("dmc/a:white:9")
    store.fail("dmc/a:white:9", "Traceback (most recent call last):\nRuntimeError: nan loss", 1.0)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    with ResultsStore.in_dir(out) as store:
        fill(store)
    return write_report(out, reps=200)


def test_the_report_has_every_table_and_figure(report):
    text = report.read_text()
    for heading in (
        "### mountaincar",
        "### dmc",
        "## Normalised to the best noise",
        "## Failed runs",
        "## Configuration",
        "## Package versions",
    ):
        assert heading in text
    for env in ENVS:
        for noise in NOISES:
            assert re.search(rf"\| {re.escape(env)} \| {noise} \| [13] \|", text)
    images = re.findall(r"!\[[^]]*\]\((figures/[^)]+\.png)\)", text)
    assert sorted(images) == sorted(
        f"figures/{name}.png"
        for name in (
            "curves_mountaincar_1",
            "msj_mountaincar_1",
            "curves_dmc_1",
            "msj_dmc_1",
            "normalized_suites",
            "normalized_overall",
        )
    )
    for image in images:
        assert (report.parent / image).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "RuntimeError: nan loss" in text
    assert '"seeds": [' in text and "| rliable | 1.2.0 |" in text
    assert "CI n/a, 1 run" in text  # dmc/b pink has a single seed


def test_the_numbers_are_iqms_of_the_final_evaluations(report):
    text = report.read_text()
    env = "dmc/a"
    finals = [final_return(env, "white", s) for s in (0, 1, 2)]
    row = next(line for line in text.splitlines() if line.startswith(f"| {env} | white |"))
    assert f"| {iqm(np.array(finals)):.4g} [" in row
    assert "| 1 [1, 1] |" in row  # success rate 1.0 at the last evaluation of every run
    # Normalised: pink is best everywhere, perlin scores final(perlin)/final(pink) per env.
    suites_row = next(line for line in text.splitlines() if line.startswith("| dmc | 2 |"))
    assert suites_row.endswith("| 1.000 ± 0.000 |")


def test_the_report_is_reproducible(report):
    first = report.read_text().split("\n", 3)[3]  # below the line with the generation time
    second = write_report(report.parent, reps=200).read_text().split("\n", 3)[3]
    assert first == second


def test_an_empty_store_reports_that_nothing_is_complete(tmp_path):
    with ResultsStore.in_dir(tmp_path) as store:
        store.add_runs(
            [
                {
                    "run_id": "x",
                    "env": "E",
                    "suite": "base",
                    "noise": "white",
                    "seed": 0,
                    "config_json": "{}",
                    "config_hash": "h",
                }
            ]
        )
    text = write_report(tmp_path).read_text()
    assert "No run is complete yet" in text and "1 pending" in text


def test_a_dir_without_store_is_an_error(tmp_path):
    with pytest.raises(ValueError, match="no results store"):
        write_report(tmp_path)


def test_training_successes_are_counted_per_noise_for_envs_with_is_success(tmp_path):
    # Two maze runs per noise; perlin's seed 1 finds the goal in 3 of 4 + 1 of 2 episodes.
    found = {
        ("perlin", 0): (0.0, 0.0),
        ("perlin", 1): (0.75, 0.5),
        ("white", 0): (0.0, 0.0),
        ("white", 1): (0.0, 0.0),
    }
    with ResultsStore.in_dir(tmp_path) as store:
        store.set_meta({"sweep_json": "{}", "versions": "{}"})
        for (noise, seed), (first, second) in found.items():
            run_id = f"mazes/M:{noise}:{seed}"
            store.add_runs(
                [
                    {
                        "run_id": run_id,
                        "env": "mazes/M",
                        "suite": "mazes",
                        "noise": noise,
                        "seed": seed,
                        "config_json": "{}",
                        "config_hash": "h",
                    }
                ]
            )
            store.start(run_id)
            final = 0.8 if (noise, seed) == ("perlin", 1) else 0.0
            records = [
                EvalRecord(0, "eval", 0.0, 0.0, 0.0, 0.0, None, 5),
                EvalRecord(10, "train", first, 0.0, None, first, 0.3, 4),
                EvalRecord(20, "train", second, 0.0, None, second, 0.3, 2),
                EvalRecord(20, "eval", final, 0.0, final, final, None, 5),
            ]
            store.complete(run_id, records, 1.0)
    text = write_report(tmp_path, reps=100).read_text()
    assert "| mazes/M | perlin | 2 | 12 | 4 | 1/2 | 0 0.8 |" in text
    assert "| mazes/M | white | 2 | 12 | 0 | 0/2 | 0 0 |" in text


def test_envs_without_is_success_have_no_training_success_section(report):
    assert "## Success during training" not in report.read_text()


def test_a_suite_of_one_env_has_no_standard_error(report):
    text = report.read_text()
    row = next(line for line in text.splitlines() if line.startswith("| mountaincar | 1 |"))
    cells = row.strip("|").split("|")[2:]
    assert [cell.strip().endswith("± n/a") for cell in cells] == [True] * len(NOISES)
    assert "± 0.000" not in row


def test_the_report_leaves_no_file_beside_the_store(report):
    assert sorted(path.name for path in report.parent.iterdir()) == [
        "figures",
        "report.md",
        "results.sqlite",
    ]


def test_solve_rates_count_both_readings_above_gymnasiums_threshold(report):
    text = report.read_text()
    assert "## Solve rates" in text
    section = text.split("## Solve rates", 1)[1].split("\n## ", 1)[0]
    # MountainCar's threshold is 90; the fake finals (46 to 68) and training returns (1) are below.
    env = "mountaincar/MountainCarContinuous-v0"
    for noise in NOISES:
        assert (
            f"| {env} | {noise} | 90 | 0/3 0.00 [0.00, 0.56] | 0/3 0.00 [0.00, 0.56] |" in section
        )
    assert "dmc/a" not in section  # no gymnasium threshold, no row


def test_training_return_is_the_mean_of_the_last_100_episodes():
    records = pd.DataFrame(
        {
            "run_id": ["r"] * 4,
            "env": ["e"] * 4,
            "suite": ["s"] * 4,
            "noise": ["n"] * 4,
            "seed": [0] * 4,
            "kind": ["eval", "train", "train", "train"],
            "timestep": [300, 100, 200, 300],
            "return_mean": [5.0, -50.0, 10.0, 40.0],
            "success_rate": [None] * 4,
            "stochastic_return_mean": [4.0, None, None, None],
            "msj": [None, 0.1, 0.2, 0.3],
            "episodes": [5, 70, 60, 60],
        }
    )
    (row,) = final_scores(records).itertuples()
    # The last two train records hold 120 >= 100 episodes; the first is outside the window.
    assert row.final_train_return == pytest.approx((10.0 * 60 + 40.0 * 60) / 120)
    assert row.final_return == 5.0
