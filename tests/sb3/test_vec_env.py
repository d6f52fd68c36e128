"""NoiseResetVecEnv: per-env restarts for models built the SB3 way and by make_model."""

import numpy as np
import pytest
import torch as th
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback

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


def _expected_resets(steps: int, on_policy: bool = True) -> list[tuple[int, list[int] | None]]:
    """Env i is truncated every LIMITS[i] steps; all streams restart when learn resets the env.

    PPO-family policies restart the envs that start an episode right before drawing their next
    step (so not after the last step of a learn); SAC's NoiseResetVecEnv right after the step.
    """
    expected: list[tuple[int, list[int] | None]] = [(0, [0, 1] if on_policy else None)]
    for t in range(1, steps if on_policy else steps + 1):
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


def _sac(spy: SpyNoise) -> SAC:
    return SAC(
        NoisySACPolicy,
        pendulum_vec(LIMITS),
        learning_starts=0,
        batch_size=8,
        policy_kwargs={"noise": spy, "net_arch": [8]},
    )


def test_the_sb3_way_resets_each_env_stream_at_its_episode_end_with_user_callbacks():
    spy = SpyNoise((2, 1), seed=0)
    model = PPO(
        NoisyActorCriticPolicy,
        pendulum_vec(LIMITS),
        n_steps=N_STEPS,
        batch_size=30,
        n_epochs=1,
        policy_kwargs={"noise": spy},
    )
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
    assert spy.resets == _expected_resets(N_STEPS, on_policy=False)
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
    # The last step of the first learn ended both episodes (15 = 3 * 5): restarted once, then
    # the second learn's own episode ends.
    assert spy.resets == [(N_STEPS + t, i) for t, i in _expected_resets(N_STEPS)]
    model.learn(2 * N_STEPS, reset_num_timesteps=True)
    assert spy.resets[len(_expected_resets(N_STEPS))] == (2 * N_STEPS, [0, 1])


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
    noisy = make_model("PPO", pendulum_vec([5]), n_steps=8, batch_size=8)
    assert not isinstance(noisy.env, NoiseResetVecEnv)
    assert isinstance(make_model("SAC", pendulum_vec([5])).env, NoiseResetVecEnv)
    mine = RecordWindow(None)
    for each in (model, noisy):
        _, callback = each._setup_learn(8, mine)
        assert callback is mine


def test_sac_predict_between_learns_does_not_move_the_training_streams():
    spy = SpyNoise((2, 1), seed=0)
    model = _sac(spy)
    model.learn(4)
    drawn = len(spy.samples)
    model.predict(model.get_env().reset().copy(), deterministic=False)
    assert len(spy.samples) == drawn


def test_ppo_after_set_env_still_restarts_but_sac_needs_the_resets_attached_again():
    spy = SpyNoise((2, 1), seed=0)
    model = make_model("PPO", pendulum_vec(LIMITS), noise=spy, n_steps=N_STEPS, batch_size=30)
    model.set_env(pendulum_vec(LIMITS))
    model.learn(2 * N_STEPS)
    assert spy.resets == _expected_resets(N_STEPS)
    spy = SpyNoise((2, 1), seed=0)
    model = make_model("SAC", pendulum_vec(LIMITS), noise=spy, learning_starts=0, batch_size=8)
    model.set_env(pendulum_vec(LIMITS))
    with pytest.raises(ValueError, match=r"call perlin_rl\.sb3\.attach_noise_resets"):
        model.learn(2 * N_STEPS)
    attach_noise_resets(model)
    attach_noise_resets(model)  # a second call wraps nothing more
    assert not isinstance(model.env.venv, NoiseResetVecEnv)
    spy.resets.clear()
    spy.samples.clear()
    model.learn(2 * N_STEPS)
    assert spy.resets == _expected_resets(N_STEPS, on_policy=False)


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
    model.learn(16)
    buffer = model.rollout_buffer  # flattened env-major by train(): row = env * 8 + step
    obs = th.as_tensor(buffer.observations)
    with th.no_grad():
        mean = model.policy.get_distribution(obs).mode().numpy()
    eps = np.stack(spy.samples).transpose(1, 0, 2).reshape(16, 1)
    np.testing.assert_allclose(buffer.actions, mean + np.exp(-0.7) * eps, rtol=1e-5, atol=1e-6)
