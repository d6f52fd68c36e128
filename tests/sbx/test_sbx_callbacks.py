"""k_speed schedules in the sbx drop-in: the progress callback, the schedule saved with the model.

No __init__.py here: a package named tests/sbx would hide sbx itself."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from perlin_rl.sbx import NoiseProgressCallback, NoiseStreams, make_model
from speed_recording import SpeedAtRolloutStart

SCHEDULE = "lin_0.05_0.33"


def _quadratic(progress):
    return 0.05 + 0.28 * (1 - progress) ** 2


def test_a_schedule_without_the_progress_callback_refuses_to_collect_naming_it(pendulum_vec):
    model = make_model("PPO", pendulum_vec, noise_kwargs={"k_speed": SCHEDULE}, seed=0, n_steps=8)
    with pytest.raises(ValueError, match=r"pass callback=perlin_rl\.sbx\.NoiseProgressCallback"):
        model.learn(16)


@pytest.mark.slow
def test_ppo_and_td3_take_sb3s_progress_at_each_rollout_start(pendulum_vec):
    # 2 envs x 8 steps a rollout (TD3: a collection of train_freq 8 steps of the 2 envs), 64
    # steps: progress 1, 0.75, 0.5 and 0.25 at the four starts.
    expected = [0.05, 0.12, 0.19, 0.26]
    ppo = make_model(
        "PPO",
        pendulum_vec,
        noise_kwargs={"k_speed": SCHEDULE},
        seed=0,
        n_steps=8,
        batch_size=16,
        n_epochs=1,
    )
    record = SpeedAtRolloutStart(lambda m: m.policy.noise_streams.training)
    ppo.learn(64, callback=[NoiseProgressCallback(), record])
    np.testing.assert_allclose(record.speeds, expected, rtol=0, atol=1e-15)
    td3 = make_model("TD3", pendulum_vec, noise_kwargs={"k_speed": SCHEDULE}, seed=0, train_freq=8)
    record = SpeedAtRolloutStart(lambda m: m.action_noise.process)
    td3.learn(64, callback=[NoiseProgressCallback(), record])
    np.testing.assert_allclose(record.speeds, expected, rtol=0, atol=1e-15)


@pytest.mark.slow
@pytest.mark.parametrize("k_speed", [SCHEDULE, _quadratic])
def test_sac_saves_its_schedule_and_positions_and_load_goes_on(k_speed, tmp_path, pendulum_vec):
    model = make_model(
        "SAC",
        pendulum_vec,
        noise_kwargs={"k_speed": k_speed},
        seed=0,
        learning_starts=0,
        train_freq=8,
        gradient_steps=1,
    )
    model.learn(32, callback=NoiseProgressCallback())
    model.save(tmp_path / "model")
    loaded = type(model).load(tmp_path / "model")
    ours, theirs = model.policy.noise_streams, loaded.policy.noise_streams
    assert theirs.state_json() == ours.state_json()
    assert theirs.training.k_speed == ours.training.k_speed == pytest.approx(k_speed_at(k_speed))
    assert theirs.progress == ours.progress == 0.5
    np.testing.assert_array_equal(ours.training.sample(), theirs.training.sample())


def k_speed_at(k_speed) -> float:
    """The speed at progress 0.5 (the last collection's start of `learn(32)` above)."""
    return 0.19 if k_speed == SCHEDULE else _quadratic(0.5)


def test_pickled_streams_hold_a_linear_schedule_as_json_and_a_callable_beside_it():
    linear = NoiseStreams("perlin", {"k_speed": SCHEDULE}, action_dim=1, seed=0)
    linear.bind(2)
    state = linear.__getstate__()
    assert all(isinstance(value, str | int) for value in state.values())
    assert f'"k_speed": "{SCHEDULE}"' in state["params_json"]
    callable_streams = NoiseStreams("perlin", {"k_speed": _quadratic}, action_dim=1, seed=0)
    callable_streams.bind(2)
    callable_streams.set_progress(0.5)
    copy = pickle.loads(pickle.dumps(callable_streams))
    assert copy.training.k_speed == _quadratic(0.5)
    state = callable_streams.__getstate__()
    assert '"k_speed": "callable"' in state["params_json"]
    del state["k_speed_callable"]
    with pytest.raises(ValueError, match="k_speed is a callable schedule, which the saved data"):
        NoiseStreams.__new__(NoiseStreams).__setstate__(state)
