import subprocess
import sys

import gymnasium as gym
import jax.numpy as jnp
import numpy as np
import pytest
from sbx import SAC, TD3

from perlin_rl.noise import NOISE_KINDS, make_noise
from perlin_rl.sbx import (
    NoiseResetVecEnv,
    NoiseStreams,
    NoisyPPOPolicy,
    NoisySACPolicy,
    ProcessActionNoise,
    make_model,
)

N_ENVS = 2
SEED = 5


def _reference_eps(kind, n_steps, dones, seed=SEED, restart=True):
    """The numpy process's eps, restarted on reset and at each env's episode end."""
    process = make_noise(kind, (N_ENVS, 1), seed=seed)
    process.reset()
    eps = []
    for step in range(n_steps):
        # A copy: a sample may be a view of a buffer that a later reset redraws.
        eps.append(process.sample().copy())
        if restart and dones[step].any():
            process.reset(np.flatnonzero(dones[step]))
    return np.stack(eps)


def _gaussian_probe(model, squashed=False):
    """The policy's Gaussian mean and std at an observation, with the current parameters."""

    def probe(obs):
        actor = model.policy.actor_state
        dist = actor.apply_fn(actor.params, jnp.asarray(obs))
        base = dist.distribution if squashed else dist
        return np.asarray(base.mean()), np.asarray(base.stddev())

    return probe


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["perlin", "pink"])
def test_ppo_env_sees_the_numpy_process_restarted_at_episode_ends(kind, recorder):
    # A small std keeps every action inside [-2, 2], so no clipping hides eps.
    model = make_model(
        "PPO",
        recorder,
        noise=kind,
        seed=SEED,
        n_steps=32,
        batch_size=64,
        n_epochs=1,
        policy_kwargs={"log_std_init": -2.0},
    )
    recorder.probe = _gaussian_probe(model)
    model.learn(32 * N_ENVS)
    n = len(recorder.steps)
    assert n == 32 and np.stack(recorder.dones).any(axis=0).all()
    # float32 forward passes: eps is recovered to ~1e-6 relative; 1e-3 leaves room.
    got = np.stack([(actions - mean) / std for (mean, std), actions in recorder.steps])
    want = _reference_eps(kind, n, recorder.dones)
    np.testing.assert_allclose(got, want, atol=1e-3)
    if kind != "white":
        unrestarted = _reference_eps(kind, n, recorder.dones, restart=False)
        assert np.abs(got - unrestarted).max() > 0.1


@pytest.mark.slow
def test_sac_env_sees_the_numpy_process_restarted_at_episode_ends(recorder):
    model = make_model(
        "SAC",
        recorder,
        noise="perlin",
        seed=SEED,
        learning_starts=0,
        train_freq=4,
        gradient_steps=1,
        policy_kwargs={"net_arch": [16]},
    )
    recorder.probe = _gaussian_probe(model, squashed=True)
    model.learn(30 * N_ENVS)
    got = np.stack(
        [
            (np.arctanh(np.clip(actions / 2.0, -0.999999, 0.999999)) - mean) / std
            for (mean, std), actions in recorder.steps
        ]
    )
    want = _reference_eps("perlin", len(got), recorder.dones)
    # atanh near +-1 amplifies float32 rounding; tanh(3) = 0.995 keeps it below 1e-3.
    close = np.abs(want) < 2.5
    np.testing.assert_allclose(got[close], want[close], atol=2e-3)
    assert close.mean() > 0.9


@pytest.mark.slow
def test_td3_action_noise_is_the_numpy_process_restarted_at_episode_ends(recorder):
    model = make_model(
        "TD3",
        recorder,
        noise="perlin",
        noise_kwargs={"sigma": 0.2},
        seed=SEED,
        learning_starts=0,
        train_freq=4,
        gradient_steps=1,
        policy_kwargs={"net_arch": [16]},
    )
    assert isinstance(model.action_noise, ProcessActionNoise)
    recorder.probe = lambda obs: model.predict(obs, deterministic=True)[0]
    model.learn(30 * N_ENVS)
    got = np.stack([(actions - mean) / 2.0 / 0.2 for mean, actions in recorder.steps])
    want = _reference_eps("perlin", len(got), recorder.dones)
    # TD3 clips mean + noise to [-1, 1] in the scaled space: compare where it does not.
    means = np.stack([mean for mean, _ in recorder.steps])
    free = np.abs(means / 2.0 + 0.2 * want) < 0.99
    np.testing.assert_allclose(got[free], want[free], atol=1e-4)
    assert free.mean() > 0.5


def test_streams_are_independent_per_env():
    streams = NoiseStreams("perlin", None, action_dim=1, seed=SEED)
    streams.bind(2)
    eps = np.stack([streams.training_eps() for _ in range(200)])
    # Two independent unit-variance AR-like sequences of 200 steps: |corr| >> 0.9 is excluded.
    assert abs(np.corrcoef(eps[:, 0, 0], eps[:, 1, 0])[0, 1]) < 0.9
    assert np.abs(eps[:, 0] - eps[:, 1]).max() > 0.5


@pytest.mark.parametrize("algo", ["PPO", "SAC"])
def test_deterministic_predict_is_noise_free_and_leaves_the_streams(algo):
    model = make_model(algo, "Pendulum-v1", seed=SEED)
    streams = model.policy.noise_streams
    before = streams.state_json()
    obs = np.array([0.3, -0.2, 0.1], np.float32)
    first, _ = model.predict(obs, deterministic=True)
    second, _ = model.predict(obs, deterministic=True)
    np.testing.assert_array_equal(first, second)
    # A stochastic predict outside collection uses the evaluation streams, not the training one.
    model.predict(obs, deterministic=False)
    assert streams.state_json() == before


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["PPO", "SAC", "TD3"])
def test_save_load_restores_the_noise_state(algo, tmp_path, pendulum_vec):
    kw = (
        {"n_steps": 16, "batch_size": 16, "n_epochs": 1}
        if algo == "PPO"
        else {"learning_starts": 0, "train_freq": 8, "gradient_steps": 1}
    )
    model = make_model(algo, pendulum_vec, noise="pink", seed=SEED, **kw)
    model.learn(32)
    model.save(tmp_path / "model")
    cls = type(model)
    loaded = cls.load(tmp_path / "model")
    if algo == "TD3":
        ours, theirs = model.action_noise.process, loaded.action_noise.process
        np.testing.assert_array_equal(
            [ours.sample() for _ in range(5)], [theirs.sample() for _ in range(5)]
        )
        return
    ours, theirs = model.policy.noise_streams, loaded.policy.noise_streams
    assert theirs.state_json() == ours.state_json()
    np.testing.assert_array_equal(
        [ours.training_eps() for _ in range(5)], [theirs.training_eps() for _ in range(5)]
    )


def test_pickled_streams_are_plain_data():
    streams = NoiseStreams("perlin", {"k_speed": 0.1}, action_dim=2, seed=SEED)
    streams.bind(3)
    streams.training_eps()
    state = streams.__getstate__()
    assert all(isinstance(v, str | int) for v in state.values())
    copy = NoiseStreams.__new__(NoiseStreams)
    copy.__setstate__(state)
    np.testing.assert_array_equal(copy.training_eps(), streams.training_eps())


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("not json", "not JSON"),
        ('{"format": 0}', "expected format 1"),
        ('{"format": 1, "seed": -1, "training": null}', "seed must be an int"),
    ],
)
def test_a_bad_noise_state_is_refused_in_one_line(text, match):
    streams = NoiseStreams("perlin", None, action_dim=1, seed=SEED)
    with pytest.raises(ValueError, match=match):
        streams.load_state_json(text)


def test_a_state_of_another_noise_is_refused():
    pink = NoiseStreams("pink", None, action_dim=1, seed=SEED)
    pink.bind(1)
    perlin = NoiseStreams("perlin", None, action_dim=1, seed=SEED)
    with pytest.raises(ValueError, match="this policy's noise is 'perlin'"):
        perlin.load_state_json(pink.state_json())


def test_make_model_builds_the_noisy_policies_and_the_reset_wrapper():
    ppo = make_model("PPO", "Pendulum-v1", seed=0)
    sac = make_model("SAC", "Pendulum-v1", seed=0)
    assert isinstance(ppo.policy, NoisyPPOPolicy) and isinstance(sac.policy, NoisySACPolicy)
    assert isinstance(ppo.env, NoiseResetVecEnv) and isinstance(sac.env, NoiseResetVecEnv)
    assert type(sac) is SAC
    assert ppo.policy.noise_streams.seed == 0


def test_td3_takes_a_process_of_its_own():
    process = make_noise("ou", (1, 1), seed=3)
    model = make_model("TD3", "Pendulum-v1", noise=process, noise_kwargs={"sigma": 0.3})
    assert type(model) is TD3 and model.action_noise.process is process


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"algo": "A2C"}, "choose one of: PPO, SAC, TD3, DDPG"),
        ({"noise": "gsde"}, "gsde is not available in sbx"),
        ({"noise": "purple"}, "choose one of"),
        ({"use_sde": True}, "make_model sets 'use_sde'"),
    ],
)
def test_make_model_refuses_bad_input_in_one_line(kwargs, match):
    args = {"algo": "SAC", "env": "Pendulum-v1", **kwargs}
    with pytest.raises(ValueError, match=match):
        make_model(**args)


def test_a_discrete_action_space_is_refused():
    with pytest.raises(ValueError, match="continuous Box action space"):
        make_model("PPO", gym.make("CartPole-v1"))


@pytest.mark.parametrize("kind", NOISE_KINDS)
def test_every_noise_kind_streams_and_round_trips_its_state(kind):
    streams = NoiseStreams(kind, None, action_dim=2, seed=SEED)
    streams.bind(3)
    assert streams.training_eps().shape == (3, 2)
    copy = NoiseStreams(kind, None, action_dim=2, seed=0)
    copy.load_state_json(streams.state_json())
    np.testing.assert_array_equal(copy.training_eps(), streams.training_eps())


def test_importing_perlin_rl_sbx_imports_neither_sb3_nor_jax_of_ours_and_patches_nothing():
    code = (
        "import sys, sbx; before = (sbx.SAC.policy_aliases, sbx.PPO.policy_aliases);"
        "import perlin_rl.sbx;"
        "assert (sbx.SAC.policy_aliases, sbx.PPO.policy_aliases) == before;"
        "print(sorted(m for m in sys.modules if m.startswith(('perlin_rl.sb3', 'perlin_rl.jax'))))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"
