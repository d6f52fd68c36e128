import numpy as np
import pytest

from perlin_rl.noise import NOISE_KINDS, make_noise
from perlin_rl.sb3.streams import NoiseStreams


def _bound(kind: str = "perlin", n_envs: int = 3, **kwargs) -> NoiseStreams:
    streams = NoiseStreams(kind, kwargs or None, action_dim=2, seed=7)
    streams.bind(n_envs)
    return streams


def test_training_stream_is_the_kind_seeded_with_the_seed():
    streams = _bound(k_speed=0.2)
    reference = make_noise("perlin", (3, 2), seed=7, k_speed=0.2)
    streams.collecting = True
    for _ in range(5):
        np.testing.assert_array_equal(streams.draw(3), reference.sample())


def test_calls_outside_the_collection_window_leave_the_training_stream_alone():
    streams = _bound()
    for batch in (1, 3, 5):  # 3 == n_envs: same size, but not collecting
        assert streams.draw(batch).shape == (batch, 2)
    streams.collecting = True
    streams.draw(1)  # another batch size while collecting
    # The training stream's first step is still the one a fresh process gives.
    reference = make_noise("perlin", (3, 2), seed=7)
    np.testing.assert_array_equal(streams.draw(3), reference.sample())


def test_evaluation_streams_are_seeded_and_distinct_from_training():
    a, b = _bound(), _bound()
    np.testing.assert_array_equal(a.draw(3), b.draw(3))
    a.collecting = True
    assert not np.array_equal(a.draw(3), b.draw(3))


def test_reset_training_resets_only_the_envs_named():
    streams, reference = _bound(), make_noise("perlin", (3, 2), seed=7)
    streams.collecting = True
    for _ in range(4):
        streams.draw(3), reference.sample()
    streams.reset_training([1])
    reference.reset([1])
    np.testing.assert_array_equal(streams.draw(3), reference.sample())


def test_bind_rebuilds_for_another_env_count_and_rejects_it_for_a_user_process():
    streams = _bound(n_envs=3)
    assert streams.bind(3) is False
    assert streams.bind(5) is True and streams.n_envs == 5
    user = NoiseStreams(make_noise("pink", (3, 2), seed=0), None, action_dim=2, seed=0)
    assert user.bind(3) is False
    with pytest.raises(ValueError, match=r"3 env streams but the training env has 5"):
        user.bind(5)


def test_state_dict_round_trip_continues_identically():
    streams = _bound()
    streams.collecting = True
    for _ in range(3):
        streams.draw(3)
    other = NoiseStreams("perlin", None, action_dim=2, seed=99)
    other.load_state_dict(streams.state_dict())
    other.collecting = True
    assert other.seed == 7
    for _ in range(3):
        np.testing.assert_array_equal(other.draw(3), streams.draw(3))


@pytest.mark.parametrize("kind", NOISE_KINDS)
def test_every_kind_builds(kind):
    assert _bound(kind).draw(3).dtype == np.float32


def test_bad_noise_raises_value_errors():
    with pytest.raises(ValueError, match=r"unknown noise 'perlinn'; choose one of: white, perlin"):
        NoiseStreams("perlinn", None, action_dim=2, seed=0)
    with pytest.raises(ValueError, match=r"does not take 'speed'; choose one of: .*k_speed"):
        NoiseStreams("perlin", {"speed": 1.0}, action_dim=2, seed=0)
    with pytest.raises(ValueError, match=r"must be \(n_envs, 2\)"):
        NoiseStreams(make_noise("white", (4, 3)), None, action_dim=2, seed=0)
    with pytest.raises(ValueError, match=r"noise_kwargs \['k_speed'\] cannot be used"):
        NoiseStreams(make_noise("white", (4, 2)), {"k_speed": 1.0}, action_dim=2, seed=0)
    with pytest.raises(ValueError, match=r"noise must be a kind name or a NoiseProcess"):
        NoiseStreams(3, None, action_dim=2, seed=0)


def test_restart_never_passes_through_and_episode_ends_do_not_restart():
    streams = NoiseStreams("pink", {"seq_len": 16384, "restart": "never"}, 2, seed=3)
    streams.bind(2)
    streams.collecting = True
    for _ in range(5):
        streams.draw(2)
    streams.reset_training([0])
    assert streams.training.params == {"seq_len": 16384, "restart": "never"}
    assert list(streams.training.state_dict()["steps"]) == [5, 5]
