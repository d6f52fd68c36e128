"""NoiseResetVecEnv: per-env restarts, set up by make_model or the one call, loud without."""

import numpy as np
import pytest
import torch as th
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback
from stable_baselines3.common.vec_env import VecNormalize, sync_envs_normalization

from perlin_rl.sb3 import (
    NoiseResetVecEnv,
    NoisyActorCriticPolicy,
    NoisySACPolicy,
    attach_noise_resets,
    make_model,
)

from .helpers import SpyNoise, pendulum_vec

LIMITS = (3, 5)
N_STEPS = 15


def _expected_resets(steps: int) -> list[tuple[int, list[int] | None]]:
    """Env i is truncated every LIMITS[i] steps; all streams restart when learn resets the env.

    The NoiseResetVecEnv restarts the envs whose episode ended right after the step, for every
    algorithm (so also after the last step of a learn).
    """
    expected: list[tuple[int, list[int] | None]] = [(0, None)]
    for t in range(1, steps + 1):
        done = [i for i, limit in enumerate(LIMITS) if t % limit == 0]
        if done:
            expected.append((t, done))
    return expected


class RecordWindow(BaseCallback):
    """Records whether the training streams were open whenever a user callback runs."""

    def __init__(self, streams) -> None:
        super().__init__()
        self.streams = streams
        self.seen: list[bool] = []

    def _on_rollout_start(self) -> None:
        self.seen.append(self.streams.collecting)

    def _on_step(self) -> bool:
        self.seen.append(self.streams.collecting)
        return True


def _sac(spy: SpyNoise, attach: bool = True) -> SAC:
    model = SAC(
        NoisySACPolicy,
        pendulum_vec(LIMITS),
        learning_starts=0,
        batch_size=8,
        policy_kwargs={"noise": spy, "net_arch": [8]},
    )
    if attach:
        attach_noise_resets(model)
    return model


def _ppo(spy: SpyNoise, attach: bool = True) -> PPO:
    model = PPO(
        NoisyActorCriticPolicy,
        pendulum_vec(LIMITS),
        n_steps=N_STEPS,
        batch_size=30,
        n_epochs=1,
        policy_kwargs={"noise": spy},
    )
    if attach:
        attach_noise_resets(model)
    return model


def test_ppo_built_the_sb3_way_without_the_call_raises_at_its_first_training_sample():
    spy = SpyNoise((2, 1), seed=0)
    model = _ppo(spy, attach=False)
    with pytest.raises(ValueError, match=r"call perlin_rl\.sb3\.attach_noise_resets\(model\)"):
        model.learn(2 * N_STEPS)
    assert spy.samples == []  # refused before the first draw
    assert model.num_timesteps == 0


def test_sac_built_the_sb3_way_without_the_call_raises_at_its_first_update():
    spy = SpyNoise((2, 1), seed=0)
    model = _sac(spy, attach=False)
    with pytest.raises(ValueError, match=r"call perlin_rl\.sb3\.attach_noise_resets\(model\)"):
        model.learn(2 * N_STEPS)
    assert model.num_timesteps == 2  # one collection step of 2 envs, then the refused update


def test_the_sb3_way_resets_each_env_stream_at_its_episode_end_with_user_callbacks():
    spy = SpyNoise((2, 1), seed=0)
    model = _ppo(spy)
    recorder = RecordWindow(model.policy.noise_streams)
    model.learn(2 * N_STEPS, callback=[recorder])
    assert spy.resets == _expected_resets(N_STEPS)
    assert len(spy.samples) == N_STEPS  # one draw per step, none by the callbacks
    assert recorder.seen and not any(recorder.seen)
    assert model.policy.noise_streams.collecting is False


def test_sac_draws_one_training_step_per_env_step_and_none_for_its_gradient_steps():
    spy = SpyNoise((2, 1), seed=0)
    model = _sac(spy)
    model.learn(2 * N_STEPS)
    assert spy.resets == _expected_resets(N_STEPS)
    assert len(spy.samples) == N_STEPS
    assert model.policy.noise_streams.collecting is False


def test_make_model_resets_at_episode_ends_and_a_functional_callback_still_runs():
    spy = SpyNoise((2, 1), seed=0)
    calls = []
    model = make_model("A2C", pendulum_vec(LIMITS), noise=spy, n_steps=N_STEPS)
    model.learn(2 * N_STEPS, callback=lambda _locals, _globals: calls.append(1) or True)
    assert spy.resets == _expected_resets(N_STEPS)
    assert len(calls) == N_STEPS


def test_a_second_learn_restarts_all_streams_only_if_it_resets_the_env():
    spy = SpyNoise((2, 1), seed=0)
    model = make_model("PPO", pendulum_vec(LIMITS), noise=spy, n_steps=N_STEPS, batch_size=30)
    model.learn(2 * N_STEPS)
    spy.resets.clear()
    model.learn(2 * N_STEPS, reset_num_timesteps=False)
    # No reset of the env: only the second learn's own episode ends (the first learn's last
    # step, 15 = 3 * 5, restarted both streams right after it).
    assert spy.resets == [(N_STEPS + t, i) for t, i in _expected_resets(N_STEPS)[1:]]
    model.learn(2 * N_STEPS, reset_num_timesteps=True)
    assert spy.resets[len(_expected_resets(N_STEPS)) - 1] == (2 * N_STEPS, None)


def _train(callback_env_count: int | None) -> PPO:
    model = make_model(
        "PPO", pendulum_vec([7, 7]), noise="perlin", seed=0, n_steps=16, batch_size=32, n_epochs=2
    )
    callback = None
    if callback_env_count is not None:
        callback = EvalCallback(
            pendulum_vec([4] * callback_env_count, seed=1),
            eval_freq=3,
            n_eval_episodes=2,
            deterministic=False,
            verbose=0,
        )
    return model.learn(64, callback=callback)


def test_evaluation_during_learn_does_not_disturb_the_training_streams():
    baseline = _train(None)
    for eval_envs in (1, 2):  # 2 == number of training envs
        model = _train(eval_envs)
        np.testing.assert_array_equal(model.rollout_buffer.actions, baseline.rollout_buffer.actions)
        for a, b in zip(model.policy.parameters(), baseline.policy.parameters(), strict=True):
            th.testing.assert_close(a, b)


def test_models_without_perlin_rl_noise_are_untouched_and_callbacks_pass_through():
    model = PPO("MlpPolicy", pendulum_vec([5]), n_steps=8, batch_size=8)
    assert not isinstance(model.env, NoiseResetVecEnv)
    assert not isinstance(make_model("TD3", pendulum_vec([5])).env, NoiseResetVecEnv)
    noisy = make_model("PPO", pendulum_vec([5]), n_steps=8, batch_size=8)
    assert isinstance(noisy.env, NoiseResetVecEnv)
    assert isinstance(make_model("SAC", pendulum_vec([5])).env, NoiseResetVecEnv)
    with pytest.raises(ValueError, match="needs a model with a noisy policy, got a"):
        attach_noise_resets(model)
    mine = RecordWindow(None)
    for each in (model, noisy):
        _, callback = each._setup_learn(8, mine)
        assert callback is mine


def test_sac_predict_between_learns_with_episode_start_or_one_row_keeps_the_training_streams():
    spy = SpyNoise((2, 1), seed=0)
    model = _sac(spy)
    model.learn(4)
    drawn = len(spy.samples)
    obs = model.get_env().reset().copy()
    model.predict(obs, deterministic=False, episode_start=np.zeros(2, dtype=bool))
    model.predict(obs[:1], deterministic=False)
    assert len(spy.samples) == drawn
    # The documented limit: a predict of n_envs rows without episode_start right after a step
    # of the training env is SAC's collection call, the first one only.
    model.predict(obs, deterministic=False)
    model.predict(obs, deterministic=False)
    assert len(spy.samples) == drawn + 1


def test_vecnormalize_eval_sync_sees_the_same_chain_as_without_the_restarts():
    env = VecNormalize(pendulum_vec(LIMITS))
    model = make_model("PPO", env, noise="white", n_steps=8, batch_size=16)
    assert model.env is env and isinstance(env.venv, NoiseResetVecEnv)
    assert model.get_vec_normalize_env() is env
    evaluation = VecNormalize(pendulum_vec(LIMITS), training=False)
    model.learn(16)
    sync_envs_normalization(model.get_env(), evaluation)
    np.testing.assert_array_equal(evaluation.obs_rms.mean, env.obs_rms.mean)
    assert model.get_env().get_attr("spec")[0].id == "Pendulum-v1"


@pytest.mark.parametrize("algo", ["PPO", "SAC"])
def test_after_set_env_training_raises_until_the_resets_are_attached_again(algo: str):
    spy = SpyNoise((2, 1), seed=0)
    kwargs = {"n_steps": N_STEPS, "batch_size": 30} if algo == "PPO" else {"learning_starts": 0}
    model = make_model(algo, pendulum_vec(LIMITS), noise=spy, **kwargs)
    # Kept alive, so the check at the update is the one that refuses (a wrapper already freed
    # is refused at the first draw).
    replaced = model.env
    model.set_env(pendulum_vec(LIMITS))
    with pytest.raises(ValueError, match=r"call perlin_rl\.sb3\.attach_noise_resets"):
        model.learn(2 * N_STEPS)
    assert replaced.streams is model.policy.noise_streams
    attach_noise_resets(model)
    attach_noise_resets(model)  # a second call wraps nothing more
    assert isinstance(model.env, NoiseResetVecEnv)
    assert not isinstance(model.env.venv, NoiseResetVecEnv)
    spy.resets.clear()
    spy.samples.clear()
    model.learn(2 * N_STEPS)
    assert spy.resets == _expected_resets(N_STEPS)


def test_rollout_actions_are_the_mean_plus_std_times_the_training_eps():
    spy = SpyNoise((2, 1), seed=0)
    model = PPO(
        NoisyActorCriticPolicy,
        pendulum_vec([50, 50]),
        n_steps=8,
        batch_size=16,
        n_epochs=1,
        learning_rate=0.0,  # the policy after learn is the one that acted
        policy_kwargs={"noise": spy, "log_std_init": -0.7},
    )
    attach_noise_resets(model)
    model.learn(16)
    buffer = model.rollout_buffer  # flattened env-major by train(): row = env * 8 + step
    obs = th.as_tensor(buffer.observations)
    with th.no_grad():
        mean = model.policy.get_distribution(obs).mode().numpy()
    eps = np.stack(spy.samples).transpose(1, 0, 2).reshape(16, 1)
    np.testing.assert_allclose(buffer.actions, mean + np.exp(-0.7) * eps, rtol=1e-5, atol=1e-6)
