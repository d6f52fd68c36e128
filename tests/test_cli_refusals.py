"""A refused `train` or local `sweep` exits 2 with one line and leaves --out as it found it."""

import fcntl
import json
import sqlite3
from pathlib import Path

import pytest

from perlin_rl.cli import main
from perlin_rl.experiments.config.parsing import validate
from perlin_rl.experiments.config.sweep_config import SweepConfig
from perlin_rl.experiments.store.results_store import ResultsStore
from perlin_rl.experiments.store.schema import SCHEMA_VERSION
from perlin_rl.experiments.sweep.planning import plan

MC = "MountainCarContinuous-v0"
BUDGET = ["--timesteps", "2048", "--set", "eval_every=2048", "--set", "eval_episodes=1"]
SETTINGS = {"timesteps": 2048, "eval_every": 2048, "eval_episodes": 1}
WRITERS = {
    "train": ["train", "--env", MC, "--noise", "white", *BUDGET],
    "sweep": ["sweep", "--env", MC, "--noises", "white", "--seeds", "1", *BUDGET],
}


def _snapshot(out: Path) -> dict[str, bytes | None] | None:
    # Every entry under the dir with its bytes (None for a dir); None if the dir is absent.
    if not out.exists():
        return None
    return {
        str(path.relative_to(out)): None if path.is_dir() else path.read_bytes()
        for path in sorted(out.rglob("*"))
    }


def _refused(argv: list[str], out: Path, capsys: pytest.CaptureFixture[str]) -> str:
    before = _snapshot(out)
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert _snapshot(out) == before
    return err


def _planned(out: Path, **changes: object) -> Path:
    config = validate(
        SweepConfig, {"envs": [MC], "noises": ["white"], "seeds": [0], **SETTINGS, **changes}
    )
    with ResultsStore.in_dir(out) as store:
        plan(store, config)
    return store.path


# Each place where --out can hold nothing yet, an empty dir, or another sweep's store.
PLACES = ["new", "empty", "other store"]


def _place(tmp_path: Path, place: str) -> Path:
    out = tmp_path / "parent" / "out"
    if place != "new":
        out.mkdir(parents=True)
    if place == "other store":
        _planned(out, seeds=[7])
    return out


@pytest.mark.parametrize("place", PLACES)
@pytest.mark.parametrize("command", list(WRITERS))
@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--set", "n_envs=3"], "n_envs=3 must be a positive divisor"),
        (["--timesteps", "1e30"], "is beyond what a run can reach; give at most"),
        (["--set", "algo_kwargs.policy_kwargs.activation_fn=os.system"], "'os.system'"),
    ],
)
def test_a_refused_command_leaves_the_dir_as_found(
    tmp_path, capsys, command, place, extra, message
):
    out = _place(tmp_path, place)
    err = _refused([*WRITERS[command], *extra], out, capsys)
    assert message in err
    if place == "new":
        assert not (tmp_path / "parent").exists()


@pytest.mark.parametrize("command", list(WRITERS))
@pytest.mark.parametrize("seed", ["4294967296", "99999999999999999999999"])
def test_a_seed_no_engine_takes_is_refused_up_front(tmp_path, capsys, command, seed):
    argv = (
        [*WRITERS["train"], "--seed", seed]
        if command == "train"
        else [*WRITERS["sweep"], "--set", f"seeds=[{seed}]"]
    )
    err = _refused(argv, tmp_path / "out", capsys)
    assert f"seed {seed} is out of range; seeds must be in 0..4294967295" in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("command", list(WRITERS))
def test_the_corrected_rerun_after_a_refusal_is_not_blocked(tmp_path, capsys, command):
    out = tmp_path / "out"
    _refused([*WRITERS[command], "--set", "n_envs=3"], out, capsys)
    config = validate(SweepConfig, {"envs": [MC], "noises": ["white"], "seeds": [0], "n_envs": 2})
    with ResultsStore.in_dir(out) as store:
        assert plan(store, config)  # a fresh store: the refused one left nothing


@pytest.mark.parametrize("command", list(WRITERS))
def test_a_store_of_another_config_is_not_touched(tmp_path, capsys, command):
    _planned(tmp_path, seeds=[3, 4])
    err = _refused(WRITERS[command], tmp_path, capsys)
    assert "holds results of another config" in err


@pytest.mark.parametrize("command", list(WRITERS))
def test_a_store_with_another_resolved_run_is_not_touched(tmp_path, capsys, command):
    path = _planned(tmp_path)
    with sqlite3.connect(path) as db:
        db.execute("UPDATE runs SET config_hash = '0000000000000000'")
    db.close()
    err = _refused(WRITERS[command], tmp_path, capsys)
    assert "was made with another resolved config" in err


def test_a_jax_store_is_not_touched_by_the_local_backend(tmp_path, capsys):
    path = _planned(tmp_path)
    with ResultsStore(path) as store:
        store.set_meta({"engine": "jax"})
    err = _refused(WRITERS["sweep"], tmp_path, capsys)
    assert "holds runs of the jax engine" in err


@pytest.mark.parametrize("command", list(WRITERS))
def test_a_dir_another_driver_holds_is_not_touched(tmp_path, capsys, command):
    _planned(tmp_path)
    with open(tmp_path / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        err = _refused(WRITERS[command], tmp_path, capsys)
    assert "another sweep is writing to" in err


@pytest.mark.parametrize("command", list(WRITERS))
def test_a_newer_store_schema_is_refused_and_not_touched(tmp_path, capsys, command):
    path = _planned(tmp_path)
    with ResultsStore(path) as store:
        store.set_meta({"schema": "99", "versions": json.dumps({"perlin-rl": "9.9.9"})})
    err = _refused(WRITERS[command], tmp_path, capsys)
    assert f"has store schema '99', newer than the schema {SCHEMA_VERSION}" in err
    assert "upgrade perlin-rl" in err


def test_a_report_of_a_newer_store_schema_exits_2(tmp_path, capsys):
    path = _planned(tmp_path)
    with ResultsStore(path) as store:
        store.set_meta({"schema": "99"})
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "has store schema '99'" in err
    assert not (tmp_path / "report.md").exists()


@pytest.mark.parametrize("command", [*WRITERS, "sweep-jax"])
def test_an_out_that_is_a_file_exits_2_before_any_backend(tmp_path, capsys, command):
    taken = tmp_path / "taken"
    taken.write_text("mine\n")
    argv = (
        [*WRITERS["sweep"], "--backend", "jax", "--env", "Pendulum-v1"]
        if command == "sweep-jax"
        else WRITERS[command]
    )
    err = _refused(argv, taken, capsys)
    assert f"output dir {str(taken)!r} is a file; give a directory" in err
    assert taken.read_text() == "mine\n"


@pytest.mark.parametrize("command", list(WRITERS))
def test_an_empty_out_is_refused(tmp_path, capsys, command, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main([*WRITERS[command], "--out", ""]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out is empty; give a directory" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("place", PLACES)
def test_an_only_env_outside_the_sweep_exits_2(tmp_path, capsys, place):
    out = _place(tmp_path, place)
    err = _refused([*WRITERS["sweep"], "--only-env", "Pendulum-v1"], out, capsys)
    assert f"--only-env 'Pendulum-v1' is not an env of this sweep; its envs: {MC}" in err
