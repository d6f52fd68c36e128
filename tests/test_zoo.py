from __future__ import annotations

import csv
import importlib
import os
import subprocess
import sys
from pathlib import Path

import pytest
from rl_zoo3.exp_manager import ExperimentManager
from rl_zoo3.utils import get_class_by_name
from stable_baselines3 import PPO

from perlin_rl.envs import PAPER_NOISES, SUITE_SPECS, noise_kwargs, normalization, preset
from perlin_rl.sb3 import NoisyActorCriticPolicy
from perlin_rl.zoo import NOISY_POLICY, ZOO_SUITES, zoo_entry, zoo_hyperparams


def expected_ids() -> set[str]:
    specs = [SUITE_SPECS[name] for name in ZOO_SUITES]
    ids = {spec.gym_id(task) for spec in specs for task in spec.tasks}
    return {*ids, "default"}


@pytest.mark.parametrize("noise", PAPER_NOISES)
def test_every_paper_noise_has_a_conf_module_covering_every_zoo_env(noise: str) -> None:
    module = importlib.import_module(f"perlin_rl.zoo.{noise}")
    assert set(module.hyperparams) == expected_ids()
    assert "MountainCarContinuous-v0" in module.hyperparams
    assert "PerlinRL/MazeStatic-v0" in module.hyperparams
    assert "dm_control/cheetah-run-v0" in module.hyperparams


def test_perlin_entry_is_the_preset_with_the_noisy_policy() -> None:
    entry = zoo_hyperparams("perlin")["MountainCarContinuous-v0"]
    want = preset("mountaincar", noise="perlin")
    assert entry["policy"] == NOISY_POLICY
    assert get_class_by_name(entry["policy"]) is NoisyActorCriticPolicy
    assert entry["n_envs"] == 4
    assert entry["normalize"] == normalization("mountaincar")
    for key in ("n_steps", "batch_size", "n_epochs", "learning_rate", "gae_lambda", "gamma"):
        assert entry[key] == want[key]
    policy_kwargs = entry["policy_kwargs"]
    assert policy_kwargs["noise"] == "perlin"
    assert policy_kwargs["noise_kwargs"] == noise_kwargs("mountaincar", "perlin")
    assert policy_kwargs["noise_kwargs"] == {"k_speed": 0.33}
    assert policy_kwargs["net_arch"] == want["policy_kwargs"]["net_arch"]


def test_gsde_entry_is_sb3_gsde_with_table_1_column() -> None:
    entry = zoo_entry("base", "gsde")
    assert entry["policy"] == "MlpPolicy"
    assert entry["use_sde"] is True
    assert entry["sde_sample_freq"] == 4
    assert (entry["n_epochs"], entry["batch_size"]) == (20, 2048)
    assert "noise" not in entry["policy_kwargs"]


def test_white_and_pink_take_no_noise_kwargs() -> None:
    for noise in ("white", "pink", "halfbeta"):
        kwargs = zoo_entry("dmc", noise)["policy_kwargs"]
        assert (kwargs["noise"], kwargs["noise_kwargs"]) == (noise, None)


@pytest.mark.parametrize("noise", PAPER_NOISES)
def test_the_zoo_accepts_the_schedules(noise: str) -> None:
    # The Zoo turns numbers into schedules and rejects anything else (e.g. a callable clip).
    entry = dict(zoo_hyperparams(noise)["default"])
    processed = ExperimentManager._preprocess_schedules(entry)
    assert processed["learning_rate"](1.0) == pytest.approx(preset("base", noise)["learning_rate"])
    assert processed["clip_range"](0.5) == pytest.approx(0.2)


def monitor_lengths(path: Path) -> list[int]:
    with path.open() as handle:
        next(handle)  # the Monitor's JSON header line
        return [int(row["l"]) for row in csv.DictReader(handle)]


@pytest.mark.slow
def test_rl_zoo_train_runs_ppo_with_perlin_noise(tmp_path: Path) -> None:
    episode = 200
    command = [
        sys.executable,
        "-m",
        "rl_zoo3.train",
        "--algo",
        "ppo",
        "--env",
        "MountainCarContinuous-v0",
        "--conf-file",
        "perlin_rl.zoo.perlin",
        "-n",
        "2048",
        "--seed",
        "0",
        "--eval-freq",
        "-1",
        "--num-threads",
        "1",
        "--env-kwargs",
        f"max_episode_steps:{episode}",
        "-f",
        str(tmp_path / "logs"),
    ]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    result = subprocess.run(
        command, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, result.stderr[-3000:]
    run = tmp_path / "logs" / "ppo" / "MountainCarContinuous-v0_1"
    model = PPO.load(run / "MountainCarContinuous-v0.zip", device="cpu")
    assert isinstance(model.policy, NoisyActorCriticPolicy)
    streams = model.policy.noise_streams
    assert (streams.kind, streams.params, streams.n_envs) == ("perlin", {"k_speed": 0.33}, 4)
    # One rollout of 512 steps per env; every env ended episodes at steps 200 and 400, so its
    # stream restarted there and stands 112 steps into its third episode.
    assert model.n_steps == 512
    steps = streams.state_dict()["training"]["steps"]
    assert list(steps) == [512 - 2 * episode] * 4
    for i in range(4):
        assert monitor_lengths(run / f"{i}.monitor.csv") == [episode, episode]
