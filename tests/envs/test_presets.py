import math
import pickle

import pytest
from stable_baselines3 import PPO
from torch import nn

from perlin_rl.envs import MetaWorldClipSchedule, make_env, noise_kwargs, normalization, preset


def test_base_table_1():
    for suite in ("base", "mountaincar", "mazes", "mujocomaze", "d4rlmaze", "dmc"):
        p = preset(suite, "perlin")
        assert p["n_steps"] * 4 == 2048
        assert (p["batch_size"], p["n_epochs"], p["learning_rate"]) == (128, 10, 2.5e-4)
        assert (p["gae_lambda"], p["gamma"], p["clip_range"]) == (0.95, 0.99, 0.2)
        assert (p["ent_coef"], p["max_grad_norm"]) == (0.0, 0.5)
        kw = p["policy_kwargs"]
        assert kw["net_arch"] == {"pi": [64, 64], "vf": [64, 64]}
        assert kw["activation_fn"] is nn.Tanh
        assert kw["log_std_init"] == 0.0
        assert kw["ortho_init"] is True
    assert noise_kwargs("dmc", "perlin") == {"k_speed": 0.33}
    assert noise_kwargs("dmc", "white") == {}


def test_gsde_column_of_table_1():
    p = preset("base", "gsde")
    assert (p["n_epochs"], p["batch_size"], p["learning_rate"]) == (20, 2048, 2.5e-4)
    assert p["n_steps"] * 4 == 2048
    assert noise_kwargs("base", "gsde") == {"sde_sample_freq": 4}
    assert noise_kwargs("pybullet", "gsde") == {}
    assert preset("pybullet", "gsde") == preset("pybullet", "white")


def test_pybullet_table_2():
    p = preset("pybullet", "white")
    assert p["n_steps"] * 4 == 8192
    assert (p["batch_size"], p["n_epochs"], p["learning_rate"]) == (128, 20, 3e-4)
    assert (p["gae_lambda"], p["clip_range"], p["max_grad_norm"]) == (0.9, 0.4, 0.5)
    assert math.isclose(math.exp(p["policy_kwargs"]["log_std_init"]), 0.33)


def test_metaworld_table_3_and_its_clip_schedule():
    p = preset("metaworld", "halfbeta")
    assert p["n_steps"] * 4 == 16000
    assert (p["batch_size"], p["n_epochs"], p["learning_rate"]) == (500, 10, 1e-3)
    assert p["policy_kwargs"]["ortho_init"] is True
    clip = p["clip_range"]
    assert isinstance(clip, MetaWorldClipSchedule)
    # progress_remaining 1 -> 0 over training; linear over the first 2/3, then flat at 0.01.
    assert clip(1.0) == pytest.approx(0.25)
    assert clip(1 - 1 / 3) == pytest.approx(0.13)
    assert clip(1 / 3) == pytest.approx(0.01)
    assert clip(0.0) == pytest.approx(0.01)
    assert pickle.loads(pickle.dumps(clip))(0.5) == pytest.approx(clip(0.5))


def test_n_envs_keeps_the_rollout_total():
    assert preset("metaworld", n_envs=8)["n_steps"] == 2000
    assert preset("base", n_envs=1)["n_steps"] == 2048
    assert preset("base", samples="per_env")["n_steps"] == 2048
    assert preset("pybullet", n_envs=3, samples="per_env")["n_steps"] == 8192
    with pytest.raises(ValueError, match="n_envs=3"):
        preset("base", n_envs=3)


def test_normalization_and_bad_names():
    for suite in ("base", "pybullet", "metaworld", "dmc"):
        assert normalization(suite) == {"norm_obs": True, "norm_reward": True, "gamma": 0.99}
    with pytest.raises(ValueError, match=r"unknown suite 'atari'.*pybullet"):
        preset("atari")
    # The tables know only gSDE's column and Perlin's k_speed; the noise layer checks names.
    assert preset("base", "ou") == preset("base", "white") != preset("base", "gsde")
    assert noise_kwargs("base", "ou") == {}


def test_sb3_ppo_takes_the_preset():
    venv = make_env("MountainCarContinuous-v0", n_envs=4, seed=0)
    model = PPO("MlpPolicy", venv, seed=0, **preset("metaworld"))
    assert model.n_steps == 4000 and model.batch_size == 500
    assert model.clip_range(1.0) == pytest.approx(0.25)
    assert model.policy.log_std.detach().abs().max().item() == 0.0


def test_sb3_ppo_takes_the_gsde_column():
    venv = make_env("Pendulum-v1", n_envs=4, seed=0)
    model = PPO(
        "MlpPolicy",
        venv,
        seed=0,
        use_sde=True,
        **noise_kwargs("base", "gsde"),
        **preset("base", "gsde"),
    )
    assert (model.sde_sample_freq, model.n_epochs, model.batch_size) == (4, 20, 2048)
    assert model.n_steps * model.n_envs == model.batch_size
