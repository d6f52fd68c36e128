"""The callbacks: the MSJ and std ExplorationLogCallback logs, the progress of k_speed schedules."""

import numpy as np
import pytest
from stable_baselines3 import PPO, SAC, TD3

from perlin_rl.noise import make_noise
from perlin_rl.sb3 import (
    MSJ_KEY,
    STD_KEY,
    ExplorationLogCallback,
    NoiseProgressCallback,
    ProcessActionNoise,
    exploration_std,
    make_model,
)
from speed_recording import SpeedAtRolloutStart

from .helpers import pendulum_vec


def _rollout_msj(actions: np.ndarray, episode_starts: np.ndarray) -> float:
    """Per-env MSJ of one rollout without jerks across episode starts, averaged over envs."""
    squared = np.mean(np.diff(actions, axis=0) ** 2, axis=2)  # (n_steps - 1, n_envs)
    valid = ~episode_starts[1:].astype(bool)
    return float(np.mean(np.sum(squared * valid, axis=0) / np.sum(valid, axis=0)))


def test_ppo_logs_the_msj_of_the_last_rollout_and_the_policy_std(capture):
    logger, writer = capture
    model = make_model(
        "PPO",
        pendulum_vec([10, 13]),
        noise="perlin",
        noise_kwargs={"k_speed": 0.3},
        seed=0,
        n_steps=32,
        batch_size=64,
        n_epochs=1,
        policy_kwargs={"log_std_init": -0.5},
    )
    model.set_logger(logger)
    model.learn(64, callback=ExplorationLogCallback())
    # train() flattened the actions env-major, (n_envs * n_steps, dim); episode_starts it keeps.
    actions = model.rollout_buffer.actions.reshape(2, 32, 1).transpose(1, 0, 2)
    starts = model.rollout_buffer.episode_starts
    executed = np.clip(actions, model.action_space.low, model.action_space.high)
    assert writer.values(MSJ_KEY) == [pytest.approx(_rollout_msj(executed, starts))]
    assert writer.values(STD_KEY) == [pytest.approx(np.exp(-0.5), rel=1e-6)]


def test_smooth_perlin_has_far_lower_msj_than_white_at_the_same_std(capture):
    logger, writer = capture
    msj = {}
    for noise, kwargs in (("white", None), ("perlin", {"k_speed": 0.02})):
        model = make_model(
            "PPO",
            pendulum_vec([200, 200]),
            noise=noise,
            noise_kwargs=kwargs,
            seed=0,
            n_steps=256,
            batch_size=512,
            n_epochs=1,
        )
        model.set_logger(logger)
        model.learn(512, callback=ExplorationLogCallback())
        msj[noise] = writer.values(MSJ_KEY)[-1]
    # White eps of unit std: each jerk^2 is (e_t - e_{t-1})^2 with mean 2 and sd 2*sqrt(2); the
    # mean of 2 x 255 such (lag-1 correlated) values has a standard error below 0.2, so white is
    # in (1.2, 2.6) even with the clipping at +-2. Perlin at k_speed 0.02 moves eps by about
    # 0.02 * |slope| < 0.1 per step, so its MSJ is below 0.01: a ratio far beyond 0.05.
    assert 1.2 < msj["white"] < 2.6
    assert msj["perlin"] < 0.05 * msj["white"]


def test_td3_logs_sigma_as_the_std(capture):
    logger, writer = capture
    noise = ProcessActionNoise(make_noise("perlin", (2, 1), seed=0), sigma=0.3)
    model = TD3("MlpPolicy", pendulum_vec([5, 5]), action_noise=noise, learning_starts=1000)
    model.set_logger(logger)
    model.learn(2 * 10, log_interval=1, callback=ExplorationLogCallback())
    assert writer.values(STD_KEY) and np.allclose(writer.values(STD_KEY), 0.3)
    assert writer.values(MSJ_KEY) and all(v > 0 for v in writer.values(MSJ_KEY))


def test_gsde_from_make_model_logs_smoothness_and_without_the_callback_nothing(capture):
    logger, writer = capture
    model = make_model(
        "PPO",
        pendulum_vec([9, 9]),
        noise="gsde",
        noise_kwargs={"sde_sample_freq": 4},
        seed=0,
        n_steps=16,
        batch_size=32,
        n_epochs=1,
    )
    model.set_logger(logger)
    model.learn(32, callback=[ExplorationLogCallback()])
    assert model.use_sde and model.sde_sample_freq == 4
    assert len(writer.values(MSJ_KEY)) == 1 and len(writer.values(STD_KEY)) == 1
    model.learn(32)
    assert len(writer.values(MSJ_KEY)) == 1 and not hasattr(model, "_perlin_rl_log_smoothness")


def test_exploration_std_needs_an_observation():
    model = PPO("MlpPolicy", pendulum_vec([5]), policy_kwargs={"log_std_init": -1.0})
    assert exploration_std(model, None) is None
    assert exploration_std(model, model.env.reset()) == pytest.approx(np.exp(-1.0), rel=1e-6)


class WithoutLastObs(ExplorationLogCallback):
    """The log callback on a model that has no `_last_obs` (SB3's private) while it logs."""

    def _on_rollout_end(self) -> None:
        last_obs = self.model.__dict__.pop("_last_obs")
        try:
            assert not hasattr(self.model, "_last_obs")
            super()._on_rollout_end()
        finally:
            self.model._last_obs = last_obs
        self.seen.append((last_obs, self.locals["new_obs"], self.logger.name_to_value[STD_KEY]))

    def _init_callback(self) -> None:
        super()._init_callback()
        self.seen: list[tuple[np.ndarray, np.ndarray, float]] = []


@pytest.mark.parametrize("algo", ["PPO", "SAC"])
def test_the_std_is_taken_at_the_observations_sb3_hands_the_callback(algo):
    if algo == "PPO":
        # One rollout of 2 x 16 steps, logged before its update.
        model = PPO("MlpPolicy", pendulum_vec([5, 7]), n_steps=16, batch_size=32, n_epochs=1)
    else:  # four rollouts of 2 x 4 steps; no update before 100 steps
        model = SAC("MlpPolicy", pendulum_vec([5, 7]), learning_starts=100, train_freq=4)
    callback = WithoutLastObs()
    model.learn(32, callback=callback)
    assert len(callback.seen) == (1 if algo == "PPO" else 4)
    for last_obs, new_obs, std in callback.seen:
        # The locals' `new_obs` are the envs' last observations, the ones SB3 keeps privately.
        np.testing.assert_array_equal(new_obs, last_obs)
        if algo == "PPO":  # state-independent: exp(log_std_init) = 1
            assert std == pytest.approx(1.0, rel=1e-6)
        else:  # SAC's std before tanh, state-dependent: at these observations
            obs, _ = model.policy.obs_to_tensor(last_obs)
            _, log_std, _ = model.actor.get_action_dist_params(obs)
            log_std = log_std.detach()
            assert std == pytest.approx(float(log_std.exp().mean()), rel=1e-5)


def test_a_schedule_without_the_progress_callback_refuses_to_collect_naming_it():
    model = make_model(
        "PPO",
        pendulum_vec([6, 6]),
        noise_kwargs={"k_speed": "lin_0.05_0.33"},
        seed=0,
        n_steps=8,
        batch_size=16,
    )
    with pytest.raises(ValueError, match=r"pass callback=perlin_rl\.sb3\.NoiseProgressCallback"):
        model.learn(16)


def test_ppo_takes_sb3s_progress_at_each_rollout_start_evaluation_streams_too():
    # 2 envs x 8 steps a rollout, 64 steps: progress 1, 0.75, 0.5, 0.25 at the four starts.
    model = make_model(
        "PPO",
        pendulum_vec([6, 6]),
        noise_kwargs={"k_speed": "lin_0.05_0.33"},
        seed=0,
        n_steps=8,
        batch_size=16,
        n_epochs=1,
    )
    record = SpeedAtRolloutStart(lambda m: m.policy.noise_streams.training)
    model.learn(64, callback=[NoiseProgressCallback(), record])
    np.testing.assert_allclose(record.speeds, [0.05, 0.12, 0.19, 0.26], rtol=0, atol=1e-15)
    streams = model.policy.noise_streams
    assert streams.eval_process(1).k_speed == pytest.approx(0.26)
    # The callback counts only during its own learn: another learn without it is refused.
    with pytest.raises(ValueError, match="NoiseProgressCallback"):
        model.learn(16)


def test_td3s_action_noise_takes_the_progress_of_each_collection():
    process = make_noise("perlin", (1, 1), seed=0, k_speed="lin_0.05_0.33")
    model = TD3(
        "MlpPolicy",
        pendulum_vec([50]),
        action_noise=ProcessActionNoise(process),
        train_freq=10,
        learning_starts=20,
        seed=0,
    )
    record = SpeedAtRolloutStart(lambda m: m.action_noise.process)
    model.learn(40, callback=[NoiseProgressCallback(), record])
    np.testing.assert_allclose(record.speeds, [0.05, 0.12, 0.19, 0.26], rtol=0, atol=1e-15)
