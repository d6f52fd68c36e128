import subprocess
import sys
from pathlib import Path

import pytest

from perlin_rl.cli import main
from perlin_rl.experiments.config import SweepConfig
from perlin_rl.experiments.config_parsing import validate
from perlin_rl.experiments.store import ResultsStore
from perlin_rl.experiments.sweep import plan

MC = "MountainCarContinuous-v0"
TINY = [
    "--set",
    "eval_every=1024",
    "--set",
    "eval_episodes=1",
    "--set",
    "algo_kwargs.n_steps=128",
    "--set",
    "algo_kwargs.batch_size=64",
]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["train", "--env", "Nope-v0", "--noise", "perlin"], "unknown env 'Nope-v0'"),
        (["train", "--env", MC, "--noise", "perlinn"], "unknown noise 'perlinn'; choose one of"),
        (["train", "--env", MC, "--noise", "white", "--seed", "-1"], "config key 'seed'"),
        (["train", "--env", MC, "--noise", "white", "--timesteps", "0"], "key 'timesteps'"),
        (["train", "--env", MC, "--noise", "white", "--set", "eval_evry=1"], "'eval_evry'"),
        (["sweep", "--suite", "dmcc", "--noises", "white", "--seeds", "1"], "unknown suite 'dmcc'"),
        (
            ["sweep", "--env", MC, "--noises", "white,pinkk", "--seeds", "1"],
            "unknown noise 'pinkk'",
        ),
        (
            ["sweep", "--env", MC, "--noises", "white", "--seeds", "0"],
            "number of seeds must be > 0",
        ),
        (
            ["sweep", "--env", MC, "--noises", "white", "--seeds", "1", "--timesteps", "-5"],
            "key 'timesteps'",
        ),
        (
            ["sweep", "--env", MC, "--noises", "white", "--seeds", "1", "--workers", "0"],
            "workers must be > 0",
        ),
        (
            [
                "sweep",
                "--env",
                MC,
                "--noises",
                "white",
                "--seeds",
                "1",
                "--backend",
                "ray",
                "--ray-address",
                "127.0.0.1:1",
            ],
            "Ray address '127.0.0.1:1' does not answer",
        ),
        (
            [
                "sweep",
                "--env",
                MC,
                "--noises",
                "white",
                "--seeds",
                "1",
                "--backend",
                "ray",
                "--ray-address",
                "nohost",
            ],
            "bad Ray address 'nohost'",
        ),
        (["sweep", "--noises", "white", "--seeds", "1"], "at least one env"),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, argv, message):
    assert main([*argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_a_store_of_another_config_exits_2(tmp_path, capsys):
    config = validate(SweepConfig, {"envs": [MC], "noises": ["white"], "seeds": 1})
    with ResultsStore.in_dir(tmp_path) as store:
        plan(store, config)
    argv = ["sweep", "--env", MC, "--noises", "perlin", "--seeds", "1", "--out", str(tmp_path)]
    assert main(argv) == 2
    assert "holds results of another sweep config" in capsys.readouterr().err


def test_report_of_a_dir_without_store_exits_2(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 2
    assert "no results store" in capsys.readouterr().err


@pytest.mark.slow
def test_the_console_script_reports_bad_input_on_one_line(tmp_path):
    script = Path(sys.executable).parent / "perlin-rl"
    result = subprocess.run(
        [
            str(script),
            "sweep",
            "--env",
            MC,
            "--noises",
            "perlinn",
            "--seeds",
            "2",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2
    assert (
        result.stderr.splitlines() == [result.stderr.strip()]
        and "unknown noise 'perlinn'" in result.stderr
    )


@pytest.mark.parametrize(
    "path", sorted((Path(__file__).parents[1] / "experiments").glob("*.yaml")), ids=lambda p: p.name
)
def test_every_example_config_is_valid(path):
    from perlin_rl.experiments.config_parsing import build_sweep_config

    assert build_sweep_config(path).runs()


def test_the_demo_yaml_is_the_demo_sweep():
    from perlin_rl.experiments.config_parsing import build_sweep_config
    from perlin_rl.experiments.demo import demo_config

    yaml_path = Path(__file__).parents[1] / "experiments" / "demo.yaml"
    assert build_sweep_config(yaml_path) == demo_config()


@pytest.mark.slow
def test_train_writes_a_complete_store_and_a_rerun_skips_it(tmp_path, capsys):
    argv = [
        "train",
        "--env",
        MC,
        "--noise",
        "perlin",
        "--timesteps",
        "1024",
        *TINY,
        "--out",
        str(tmp_path),
    ]
    assert main(argv) == 0
    assert "1/1 runs complete" in capsys.readouterr().out
    with ResultsStore.in_dir(tmp_path) as store:
        (run,) = store.runs("complete")
        evals = [r["timestep"] for r in store.records(run["run_id"]) if r["kind"] == "eval"]
    assert evals == [0, 1024]
    assert (tmp_path / "tb").is_dir()
    assert main(argv) == 0
    assert main(["report", str(tmp_path), "--reps", "100"]) == 0
    assert (tmp_path / "report.md").is_file()
