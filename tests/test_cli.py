import contextlib
import os
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from perlin_rl.cli import main
from perlin_rl.experiments.config.parsing import validate
from perlin_rl.experiments.config.sweep_config import SweepConfig
from perlin_rl.experiments.store.results_store import ResultsStore
from perlin_rl.experiments.sweep.planning import plan

MC = "MountainCarContinuous-v0"
SWEEP = ["sweep", "--env", MC, "--noises", "white", "--seeds", "1"]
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
        (["train", "--env", MC, "--noise", "white", "--seed", "-1"], "seed -1 is out of range"),
        (["train", "--env", MC, "--noise", "white", "--timesteps", "0"], "key 'timesteps'"),
        (["train", "--env", MC, "--noise", "white", "--set", "eval_evry=1"], "'eval_evry'"),
        (["sweep", "--suite", "dmcc", "--noises", "white", "--seeds", "1"], "unknown suite 'dmcc'"),
        (
            ["sweep", "--env", MC, "--noises", "white,pinkk", "--seeds", "1"],
            "unknown noise 'pinkk'",
        ),
        (
            ["sweep", "--env", MC, "--noises", "white", "--seeds", "0"],
            "number of seeds must be in 1..100000, got 0",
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
        (
            [*SWEEP, "--backend", "jax", "--workers", "3"],
            "the jax backend does not take --workers; choose a backend that does: local, ray",
        ),
        (
            [*SWEEP, "--backend", "jax", "--ray-address", "127.0.0.1:1"],
            # The jax engine takes a Ray cluster: its address is checked first.
            "Ray address '127.0.0.1:1' does not answer",
        ),
        (
            [*SWEEP, "--ray-address", "127.0.0.1:1"],
            "the local backend does not take --ray-address; choose a backend that does: ray, jax",
        ),
        ([*SWEEP, "--backend", "foo"], "unknown backend 'foo'; choose one of: local, ray, jax"),
        (
            [
                "sweep",
                "--env",
                "Pendulum-v1",
                "--noises",
                "white",
                "--seeds",
                "1",
                "--backend",
                "jax",
            ],
            "env 'Pendulum-v1' has no JAX version; choose one of:",
        ),
        (
            ["sweep", "--env", "CartPole-v1", "--noises", "white", "--seeds", "1"],
            "env 'CartPole-v1': exploration noise needs a continuous Box action space",
        ),
        (
            ["train", "--env", MC, "--noise", "white", "--set", "algo_kwargs.n_steps=-4"],
            "algo_kwargs.n_steps must be an int > 0, got -4",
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
                "--set",
                "algo_kwargs.batch_size=0",
            ],
            "algo_kwargs.batch_size must be an int > 1, got 0",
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
                "--set",
                "noises.1.kind=ou",
            ],
            "'1' is not an index of a list of 1 items",
        ),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, monkeypatch, argv, message):
    # The jax backend's check sets XLA's flags: only for this test.
    monkeypatch.setenv("XLA_FLAGS", os.environ.get("XLA_FLAGS", ""))
    assert main([*argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "out").exists()  # nothing started, nothing written


def test_a_ray_address_that_is_not_ray_exits_2_quietly_before_anything_is_written(tmp_path, capsys):
    with socket.create_server(("127.0.0.1", 0)) as listener:
        address = f"127.0.0.1:{listener.getsockname()[1]}"
        argv = [*SWEEP, "--backend", "ray", "--ray-address", address, "--out", str(tmp_path / "o")]
        start = time.monotonic()
        assert main(argv) == 2
        assert time.monotonic() - start < 10.0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "answers, but not as a Ray server" in err
    assert not (tmp_path / "o").exists()


def test_timesteps_take_whole_floats_and_the_help_says_the_rounding(capsys):
    from perlin_rl.cli import build_parser

    parser = build_parser()
    args = parser.parse_args(
        ["train", "--env", MC, "--noise", "white", "--timesteps", "1e5", "--out", "x"]
    )
    assert args.timesteps == 100_000
    with pytest.raises(SystemExit):
        parser.parse_args(["sweep", "--timesteps", "1500.5", "--out", "x"])
    assert "expected a whole number of steps, got '1500.5'" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        parser.parse_args(["sweep", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert "rollout boundary" in help_text and "noises.0.noise_kwargs.k_speed=0.1" in help_text


def test_a_store_of_another_config_exits_2(tmp_path, capsys):
    config = validate(SweepConfig, {"envs": [MC], "noises": ["white"], "seeds": 1})
    with ResultsStore.in_dir(tmp_path) as store:
        plan(store, config)
    argv = ["sweep", "--env", MC, "--noises", "perlin", "--seeds", "1", "--out", str(tmp_path)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert 'holds results of another config (noises ["white"] there, ["perlin"] here)' in err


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
    from perlin_rl.experiments.config.parsing import build_sweep_config

    assert build_sweep_config(path).runs()


def test_the_demo_yaml_is_the_demo_sweep():
    from perlin_rl.experiments.config.parsing import build_sweep_config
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


def _planned_store(out: Path, seeds: int = 40) -> Path:
    config = validate(SweepConfig, {"envs": [MC], "noises": ["white"], "seeds": seeds})
    with ResultsStore.in_dir(out) as store:
        plan(store, config)
    return store.path


def _truncate(path: Path) -> None:
    data = path.read_bytes()
    assert len(data) > 32 * 1024
    path.write_bytes(data[: 16 * 1024])


DAMAGED = {
    "truncated": (_truncate, "database disk image is malformed"),
    "random bytes": (lambda p: p.write_bytes(bytes(range(256)) * 200), "file is not a database"),
}
WRITERS = {
    "train": ["train", "--env", MC, "--noise", "white"],
    "sweep": ["sweep", "--env", MC, "--noises", "white", "--seeds", "1"],
}


@pytest.mark.parametrize("damage", list(DAMAGED))
@pytest.mark.parametrize("command", ["report", *WRITERS])
def test_a_damaged_store_exits_2_naming_the_file_and_a_way_forward(
    tmp_path, capsys, command, damage
):
    path = _planned_store(tmp_path)
    spoil, problem = DAMAGED[damage]
    spoil(path)
    before = path.read_bytes()
    argv = (
        ["report", str(tmp_path)]
        if command == "report"
        else [*WRITERS[command], "--out", str(tmp_path)]
    )
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"the results store {str(path)!r} is damaged: {problem}" in err
    if command != "report":
        assert "start afresh with another --out" in err
    if damage == "truncated":
        assert f"sqlite3 {path} .recover" in err
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir() if p.name != ".lock") == ["results.sqlite"]


def test_a_report_of_an_empty_store_file_exits_2(tmp_path, capsys):
    (tmp_path / "results.sqlite").write_bytes(b"")
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "the file is empty (0 bytes)" in err


@pytest.mark.parametrize("command", [*WRITERS, "demo"])
def test_an_out_that_is_a_file_exits_2(tmp_path, capsys, command):
    taken = tmp_path / "some.yaml"
    taken.write_text("envs: []\n")
    assert main([*WRITERS.get(command, [command]), "--out", str(taken)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"output dir {str(taken)!r} is a file; give a directory" in err
    assert taken.read_text() == "envs: []\n"


@pytest.mark.parametrize("command", list(WRITERS))
def test_an_out_below_a_file_exits_2(tmp_path, capsys, command):
    (tmp_path / "file").write_text("")
    out = tmp_path / "file" / "out"
    assert main([*WRITERS[command], "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"output dir {str(out)!r} lies under the file" in err
    assert not out.exists()


def test_train_into_a_sweeps_dir_says_what_is_there(tmp_path, capsys):
    _planned_store(tmp_path, seeds=2)
    assert main([*WRITERS["train"], "--seed", "5", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "holds results of another config" in err
    assert "seeds [0, 1] there, [5] here" in err


def _wait_for_status(out: Path, status: str, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            with ResultsStore.in_dir(out, readonly=True) as store:
                if store.counts()[status]:
                    return
        except (ValueError, sqlite3.OperationalError):
            pass  # the store or its tables are not there yet
        time.sleep(0.1)
    raise AssertionError(f"no run {status} after {timeout} s")


@pytest.mark.slow
def test_sigterm_stops_train_like_ctrl_c(tmp_path):
    here = Path(__file__).parent / "experiments" / "sweep"
    driver = subprocess.Popen(
        [sys.executable, str(here / "_cli_driver.py"), *WRITERS["train"], "--out", str(tmp_path)],
        env={**os.environ, "FAKE_RUN_SECONDS": "120", "PYTHONPATH": os.pathsep.join(sys.path)},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        _wait_for_status(tmp_path, "running")
        driver.send_signal(signal.SIGTERM)
        _, err = driver.communicate(timeout=30)
    finally:
        driver.kill()
    assert driver.returncode == 130
    assert "interrupted: rerun the same command to train the run again" in err
    assert "Traceback" not in err
    with ResultsStore.in_dir(tmp_path, readonly=True) as store:
        assert store.counts() == {"pending": 1, "running": 0, "complete": 0, "failed": 0}


def _wait_for_files(folder: Path, count: int, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while len(list(folder.iterdir())) < count:
        if time.monotonic() > deadline:
            raise AssertionError(f"fewer than {count} files in {folder} after {timeout} s")
        time.sleep(0.1)


@pytest.mark.slow
@pytest.mark.parametrize("sender", ["killpg", "timeout"])
def test_sigterm_to_the_process_group_stops_a_sweep_with_no_run_left_running(tmp_path, sender):
    # Issue 28 item 7: the workers get the signal too; `timeout` sends it to the driver, then
    # to its whole group.
    here = Path(__file__).parent / "experiments" / "sweep"
    markers, log, out = tmp_path / "started", tmp_path / "log", tmp_path / "out"
    markers.mkdir()
    argv = [*WRITERS["sweep"][:-1], "2", "--workers", "2", "--out", str(out)]
    env = {**os.environ, "FAKE_RUN_SECONDS": "120", "FAKE_RUN_MARKERS": str(markers)}
    env["PYTHONPATH"] = os.pathsep.join(sys.path)
    with open(log, "w") as output:
        driver = subprocess.Popen(
            [sys.executable, str(here / "_cli_driver.py"), *argv],
            env=env,
            stdout=output,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
    try:
        _wait_for_files(markers, 2)  # both runs are sleeping in their workers
        if sender == "timeout":
            os.kill(driver.pid, signal.SIGTERM)
            # The driver may handle the first before the second arrives: one request still.
            time.sleep(0.2)
        os.killpg(driver.pid, signal.SIGTERM)
        driver.wait(timeout=30)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(driver.pid, signal.SIGKILL)
    text = log.read_text()
    assert driver.returncode == 130, text
    assert "stopping: finished runs are kept, rerun to resume" in text
    assert "Traceback" not in text
    with ResultsStore.in_dir(out, readonly=True) as store:
        assert store.counts() == {"pending": 2, "running": 0, "complete": 0, "failed": 0}
