import math

import numpy as np
import pytest
import torch as th
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.distributions import SquashedDiagGaussianDistribution
from stable_baselines3.common.evaluation import evaluate_policy

from perlin_rl.sb3 import NoisyActorCriticPolicy, NoisySACPolicy, attach_noise_resets
from perlin_rl.sb3.distributions import (
    NoisyDiagGaussianDistribution,
    NoisySquashedDiagGaussianDistribution,
    SoftplusStd,
)

from .helpers import pendulum_vec


def _ppo(seed: int = 3, **policy_kwargs) -> PPO:
    policy_kwargs.setdefault("noise", "perlin")
    return PPO(
        NoisyActorCriticPolicy, pendulum_vec([200, 200]), seed=seed, policy_kwargs=policy_kwargs
    )


def test_the_sb3_way_builds_the_noisy_gaussian():
    model = _ppo(noise="pink")
    assert isinstance(model.policy.action_dist, NoisyDiagGaussianDistribution)
    assert model.policy.noise_streams.kind == "pink"
    sac = SAC(NoisySACPolicy, pendulum_vec([200]), policy_kwargs={"noise": "perlin"})
    assert isinstance(sac.actor.action_dist, NoisySquashedDiagGaussianDistribution)
    assert sac.actor.action_dist.streams is sac.policy.noise_streams


def test_networks_are_initialised_as_plain_sb3_and_the_noise_seed_follows_the_model_seed():
    plain = PPO("MlpPolicy", pendulum_vec([200, 200]), seed=3)
    noisy = _ppo(seed=3)
    for (name, a), (_, b) in zip(
        plain.policy.named_parameters(), noisy.policy.named_parameters(), strict=True
    ):
        th.testing.assert_close(a, b, msg=name)
    assert _ppo(seed=3).policy.noise_streams.seed == noisy.policy.noise_streams.seed
    assert _ppo(seed=4).policy.noise_streams.seed != noisy.policy.noise_streams.seed


def test_predict_on_another_batch_size_works_before_and_after_binding():
    model = _ppo()
    single = model.observation_space.sample()
    assert model.predict(single)[0].shape == (1,)
    model.policy.noise_streams.bind(2)
    model.policy.noise_streams.collecting = True  # even inside the window: batch 1 != 2 envs
    assert model.predict(single)[0].shape == (1,)
    batch = np.stack([single] * 5)
    assert model.predict(batch)[0].shape == (5, 1)


def test_deterministic_predict_is_the_mean_and_consumes_no_noise():
    model = _ppo()
    obs = np.stack([model.observation_space.sample()] * 3)
    process = model.policy.noise_streams.process_for(3)
    before = process.state_dict()
    action, _ = model.predict(obs, deterministic=True)
    mean = model.policy.get_distribution(model.policy.obs_to_tensor(obs)[0]).mode()
    low, high = model.action_space.low, model.action_space.high
    np.testing.assert_allclose(action, np.clip(mean.detach().numpy(), low, high), rtol=1e-6)
    after = process.state_dict()
    assert before.keys() == after.keys()
    for key in before:
        np.testing.assert_equal(after[key], before[key])


def test_episode_start_in_predict_restarts_those_rows(monkeypatch):
    model = _ppo()
    resets: list[list[int]] = []
    process = model.policy.noise_streams.process_for(2)
    monkeypatch.setattr(process, "reset", lambda indices=None: resets.append(list(indices)))
    obs = np.stack([model.observation_space.sample()] * 2)
    model.predict(obs, episode_start=np.array([True, False]))
    model.predict(obs, episode_start=np.array([False, False]))
    model.predict(obs, episode_start=np.array([True, True]), deterministic=True)
    assert resets == [[0]]


def test_stochastic_evaluate_policy_on_one_env_runs():
    model = _ppo()
    mean_reward, _ = evaluate_policy(
        model, pendulum_vec([5]), n_eval_episodes=2, deterministic=False
    )
    assert np.isfinite(mean_reward)


def test_policy_save_and_load_keep_the_noise(tmp_path):
    model = _ppo(noise="perlin", noise_kwargs={"k_speed": 0.2})
    streams = model.policy.noise_streams
    streams.bind(2)
    streams.collecting = True
    for _ in range(3):
        streams.draw(2)
    model.policy.save(tmp_path / "policy.pt")
    loaded = NoisyActorCriticPolicy.load(tmp_path / "policy.pt")
    other = loaded.noise_streams
    assert (other.kind, other.params, other.seed) == ("perlin", {"k_speed": 0.2}, streams.seed)
    other.collecting = True
    for _ in range(3):
        np.testing.assert_array_equal(other.draw(2), streams.draw(2))


def test_bad_policy_arguments_raise_value_errors():
    with pytest.raises(ValueError, match=r"continuous Box action space, got Discrete\(2\)"):
        PPO(NoisyActorCriticPolicy, "CartPole-v1")
    with pytest.raises(ValueError, match=r"use_sde=True cannot be combined"):
        PPO(NoisyActorCriticPolicy, pendulum_vec([200]), use_sde=True)
    with pytest.raises(ValueError, match=r"unknown noise 'gsde'"):
        _ppo(noise="gsde")
    with pytest.raises(
        ValueError, match=r"'perlin' does not take 'beta'; choose one of: .*k_speed"
    ):
        _ppo(noise="perlin", noise_kwargs={"beta": 1.0})


def test_softplus_std_is_per_state_trained_and_saved(tmp_path):
    model = PPO(
        NoisyActorCriticPolicy,
        pendulum_vec([200, 200]),
        seed=3,
        n_steps=64,
        batch_size=64,
        n_epochs=2,
        policy_kwargs={"noise": "perlin", "std": "softplus", "log_std_init": math.log(0.5)},
    )
    policy = model.policy
    assert not hasattr(policy, "log_std") and isinstance(policy.std_net, SoftplusStd)
    # The optimizer holds the new head (and no stale log_std).
    optimised = {id(p) for group in policy.optimizer.param_groups for p in group["params"]}
    assert optimised == {id(p) for p in policy.parameters()}
    obs = np.stack([model.observation_space.sample() for _ in range(8)])
    obs_tensor = policy.obs_to_tensor(obs)[0]
    with th.no_grad():
        start = policy.get_distribution(obs_tensor).distribution.stddev
    # ortho_init gives the head the action net's gain 0.01: every state starts near 0.5.
    assert th.all((start - 0.5).abs() < 0.05)
    before = policy.std_net.linear.weight.detach().clone()
    attach_noise_resets(model)
    model.learn(128)
    assert not th.equal(before, policy.std_net.linear.weight)
    with th.no_grad():
        trained = policy.get_distribution(obs_tensor).distribution.stddev
    assert trained.std() > 0  # one std per state
    model.save(tmp_path / "model.zip")
    loaded = PPO.load(tmp_path / "model.zip")
    assert loaded.policy.std == "softplus"
    with th.no_grad():
        again = loaded.policy.get_distribution(obs_tensor).distribution.stddev
    th.testing.assert_close(again, trained)


def test_default_std_is_sb3s_log_std():
    policy = _ppo().policy
    assert policy.std == "sb3" and isinstance(policy.log_std, th.nn.Parameter)
    assert not hasattr(policy, "std_net")


def test_sac_softplus_std_replaces_the_log_std_head_and_keeps_the_squashed_log_prob(tmp_path):
    sac = SAC(
        NoisySACPolicy,
        pendulum_vec([200]),
        seed=1,
        learning_starts=16,
        batch_size=16,
        policy_kwargs={"noise": "perlin", "std": "softplus", "log_std_init": 0.0},
    )
    actor = sac.actor
    assert isinstance(actor.log_std, SoftplusStd) and actor.log_std.initial_std == 1.0
    optimised = {id(p) for group in actor.optimizer.param_groups for p in group["params"]}
    assert {id(p) for p in actor.log_std.parameters()} <= optimised
    obs = th.as_tensor(np.stack([sac.observation_space.sample() for _ in range(4)]))
    mean, log_std, _ = actor.get_action_dist_params(obs)
    latent = actor.latent_pi(actor.extract_features(obs, actor.features_extractor))
    th.testing.assert_close(log_std, actor.log_std(latent).clamp(-20, 2))
    th.manual_seed(5)
    actions, log_prob = actor.action_log_prob(obs)
    plain = SquashedDiagGaussianDistribution(1)
    th.manual_seed(5)
    expected_actions, expected_log_prob = plain.log_prob_from_params(mean, log_std)
    th.testing.assert_close(actions, expected_actions)
    th.testing.assert_close(log_prob, expected_log_prob)
    attach_noise_resets(sac)
    sac.learn(40)
    sac.save(tmp_path / "sac.zip")
    loaded = SAC.load(tmp_path / "sac.zip")
    assert isinstance(loaded.actor.log_std, SoftplusStd)
    with th.no_grad():
        th.testing.assert_close(
            loaded.actor.get_action_dist_params(obs)[1], sac.actor.get_action_dist_params(obs)[1]
        )


def test_bad_std_raises():
    with pytest.raises(ValueError, match="unknown std 'state'; choose one of: sb3, softplus"):
        _ppo(std="state")
