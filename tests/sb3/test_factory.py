import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from sb3_contrib import TRPO
from stable_baselines3 import PPO, SAC, TD3

from perlin_rl.noise import make_noise
from perlin_rl.sb3 import (
    MSJ_KEY,
    STD_KEY,
    ExplorationLogCallback,
    NoisyActorCriticPolicy,
    NoisySACPolicy,
    ProcessActionNoise,
    attach_noise_resets,
    make_model,
)

from .helpers import pendulum_vec

SMALL = {
    "PPO": {"n_steps": 256, "batch_size": 128, "n_epochs": 2},
    "A2C": {"n_steps": 16},
    "TRPO": {"n_steps": 256, "batch_size": 128, "n_critic_updates": 2, "cg_max_steps": 5},
    # One gradient step every 4 env steps keeps 2000 steps of off-policy training cheap.
    **{
        algo: {
            "learning_starts": 200,
            "batch_size": 64,
            "train_freq": 4,
            "policy_kwargs": {"net_arch": [64, 64]},
        }
        for algo in ("SAC", "TD3", "DDPG")
    },
}


def _draws(streams, n: int = 3) -> list[np.ndarray]:
    streams.collecting = True
    draws = [streams.draw(streams.n_envs) for _ in range(n)]
    streams.collecting = False
    return draws


def test_make_model_picks_the_noise_mechanism_per_algorithm():
    for algo in ("PPO", "A2C", "TRPO"):
        model = make_model(algo, "Pendulum-v1", noise="pink")
        assert isinstance(model.policy, NoisyActorCriticPolicy)
        assert model.policy.noise_streams.kind == "pink"
    sac = make_model("SAC", gym.make("Pendulum-v1"), noise_kwargs={"k_speed": 0.2})
    assert isinstance(sac.policy, NoisySACPolicy)
    assert sac.policy.noise_streams.params == {"k_speed": 0.2}
    td3 = make_model("TD3", pendulum_vec([5, 5, 5]), noise="ou", noise_kwargs={"sigma": 0.2})
    assert isinstance(td3.action_noise, ProcessActionNoise)
    assert td3.action_noise.process.shape == (3, 1) and td3.action_noise.process.kind == "ou"
    np.testing.assert_allclose(td3.action_noise.sigma, 0.2)
    gsde = make_model("SAC", "Pendulum-v1", noise="gsde", noise_kwargs={"sde_sample_freq": 8})
    assert gsde.use_sde and gsde.sde_sample_freq == 8


def test_user_policy_kwargs_are_kept():
    model = make_model("PPO", "Pendulum-v1", policy_kwargs={"net_arch": [8], "log_std_init": -2})
    assert model.policy.net_arch == [8] and model.policy.log_std_init == -2
    assert model.policy_kwargs["noise"] == "perlin"


def test_a_noise_process_instance_is_used_as_given():
    process = make_noise("harmonic_perlin", (2, 1), seed=0)
    assert make_model("PPO", pendulum_vec([5, 5]), noise=process).policy.noise_streams.training is (
        process
    )
    td3 = make_model("DDPG", pendulum_vec([5, 5]), noise=process, noise_kwargs={"sigma": 0.5})
    assert td3.action_noise.process is process


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"algo": "DQN"}, r"unknown algo 'DQN'; choose one of: PPO, A2C, TRPO, SAC, TD3, DDPG"),
        ({"env": "CartPole-v1"}, r"continuous Box action space, got Discrete\(2\)"),
        ({"algo": "TD3", "env": "CartPole-v1"}, r"continuous Box action space"),
        ({"noise": "perlinn"}, r"unknown noise 'perlinn'; choose one of: white, perlin.*gsde"),
        ({"algo": "TD3", "noise": "perlinn"}, r"unknown noise 'perlinn'"),
        (
            {"noise_kwargs": {"speed": 1}},
            r"'perlin' does not take 'speed'; choose one of: .*k_speed",
        ),
        ({"algo": "TD3", "noise_kwargs": {"speed": 1}}, r"does not take 'speed'"),
        ({"algo": "TD3", "noise": "gsde"}, r"gsde is not available for TD3 in Stable-Baselines3"),
        ({"algo": "DDPG", "noise": "gsde"}, r"gsde is not available for DDPG"),
        (
            {"noise": "gsde", "noise_kwargs": {"k_speed": 1}},
            r"'gsde' does not take 'k_speed'; choose one of: sde_sample_freq",
        ),
        ({"use_sde": True}, r"make_model sets 'use_sde'"),
        ({"noise": "gsde", "sde_sample_freq": 4}, r"make_model sets 'sde_sample_freq'"),
        ({"algo": "TD3", "action_noise": None}, r"make_model sets 'action_noise'"),
        ({"algo": "TD3", "noise_kwargs": {"sigma": -1.0}}, r"sigma must be finite and > 0"),
    ],
)
def test_bad_arguments_are_value_errors(kwargs, message):
    arguments = {"algo": "PPO", "env": "Pendulum-v1", **kwargs}
    with pytest.raises(ValueError, match=message):
        make_model(arguments.pop("algo"), arguments.pop("env"), **arguments)


def test_noise_kwargs_with_a_process_instance_are_a_value_error():
    process = make_noise("white", (1, 1), seed=0)
    with pytest.raises(ValueError, match=r"noise_kwargs \['k_speed'\] cannot be used"):
        make_model("PPO", "Pendulum-v1", noise=process, noise_kwargs={"k_speed": 0.1})
    with pytest.raises(ValueError, match=r"noise_kwargs \['k_speed'\] cannot be used"):
        make_model("TD3", "Pendulum-v1", noise=process, noise_kwargs={"k_speed": 0.1})


@pytest.mark.slow
@pytest.mark.parametrize("algo", list(SMALL))
def test_each_algorithm_learns_pendulum_with_perlin(algo, capture):
    logger, writer = capture
    model = make_model(
        algo,
        pendulum_vec([200]),
        noise="perlin",
        noise_kwargs={"k_speed": 0.1},
        seed=0,
        **SMALL[algo],
    )
    model.set_logger(logger)
    model.learn(2048, log_interval=1, callback=ExplorationLogCallback())
    assert model.num_timesteps >= 2048
    assert writer.values(MSJ_KEY) and np.all(np.isfinite(writer.values(MSJ_KEY)))
    assert writer.values(STD_KEY) and np.all(np.array(writer.values(STD_KEY)) > 0)


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["PPO", "SAC"])
def test_same_seed_gives_the_same_actions_and_learning_curve(algo):
    def run(seed: int):
        model = make_model(algo, pendulum_vec([50, 50], seed=None), seed=seed, **SMALL[algo])
        return model.learn(512)

    first, second, other = run(0), run(0), run(1)
    buffer = "rollout_buffer" if algo == "PPO" else "replay_buffer"
    actions = [getattr(m, buffer).actions for m in (first, second, other)]
    np.testing.assert_array_equal(actions[0], actions[1])
    assert not np.array_equal(actions[0], actions[2])
    for a, b in zip(first.policy.parameters(), second.policy.parameters(), strict=True):
        th.testing.assert_close(a, b, rtol=0, atol=0)


@pytest.mark.slow
@pytest.mark.parametrize(("algo", "cls"), [("PPO", PPO), ("TRPO", TRPO), ("SAC", SAC)])
def test_save_load_keeps_the_noise_and_training_continues(algo, cls, tmp_path):
    model = make_model(
        algo,
        pendulum_vec([40, 40]),
        noise="perlin",
        noise_kwargs={"k_speed": 0.25},
        seed=0,
        **SMALL[algo],
    )
    model.learn(512)
    model.save(tmp_path / "model.zip")
    loaded = cls.load(tmp_path / "model.zip", env=pendulum_vec([40, 40]))
    streams, restored = model.policy.noise_streams, loaded.policy.noise_streams
    assert (restored.kind, restored.params, restored.seed) == (
        "perlin",
        {"k_speed": 0.25},
        streams.seed,
    )
    for a, b in zip(_draws(restored), _draws(streams), strict=True):
        np.testing.assert_array_equal(a, b)
    steps = loaded.num_timesteps
    attach_noise_resets(loaded)  # SB3's load builds the model, so the one call is ours
    loaded.learn(512, reset_num_timesteps=False)
    assert loaded.num_timesteps >= steps + 512


@pytest.mark.slow
def test_td3_save_load_keeps_the_action_noise_state(tmp_path):
    model = make_model("TD3", pendulum_vec([40, 40]), noise="perlin", seed=0, **SMALL["TD3"])
    model.learn(300)
    model.save(tmp_path / "td3.zip")
    loaded = TD3.load(tmp_path / "td3.zip", env=pendulum_vec([40, 40]))
    assert isinstance(loaded.action_noise, ProcessActionNoise)
    for _ in range(3):
        np.testing.assert_array_equal(loaded.action_noise(), model.action_noise())
    loaded.learn(100, reset_num_timesteps=False)


@pytest.mark.slow
def test_a_fresh_process_loading_a_model_restarts_its_noise_and_keeps_training(tmp_path):
    model = make_model("PPO", pendulum_vec([6, 6]), seed=0, n_steps=16, batch_size=32, n_epochs=1)
    model.learn(32)
    model.save(tmp_path / "model.zip")
    script = (
        "import torch; torch.set_num_threads(1)\n"
        "from stable_baselines3 import PPO\n"
        "from stable_baselines3.common.env_util import make_vec_env\n"
        "from stable_baselines3.common.base_class import BaseAlgorithm\n"
        "from perlin_rl.sb3 import attach_noise_resets\n"
        f"model = PPO.load({str(tmp_path / 'model.zip')!r})\n"
        "assert not hasattr(BaseAlgorithm._setup_learn, '__wrapped__')\n"
        "model.set_env(make_vec_env('Pendulum-v1', n_envs=2, seed=1))\n"
        "attach_noise_resets(model)\n"
        "model.learn(32, reset_num_timesteps=False)\n"
        "streams = model.policy.noise_streams\n"
        "print(type(model.policy).__name__, streams.n_envs, model.num_timesteps)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120, check=True
    )
    assert done.stdout.split() == ["NoisyActorCriticPolicy", "2", "64"]
