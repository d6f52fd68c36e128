"""The per-env streams both drop-ins build on: checks, evaluation apart, the state's header."""

from __future__ import annotations

import numpy as np
import pytest

from perlin_rl.noise import make_noise
from perlin_rl.noise.streams import (
    PerEnvStreams,
    check_header_seed,
    check_training_header,
    expected_arrays,
)


def _bad(reason: str) -> ValueError:
    return ValueError(f"bad state: {reason}")


def test_evaluation_draws_never_move_the_training_streams():
    streams, twin = (PerEnvStreams("perlin", None, 2, seed=3) for _ in range(2))
    assert streams.bind(4) and not streams.bind(4)
    twin.bind(4)
    streams.eval_process(4).sample()
    streams.eval_process(1).sample()
    np.testing.assert_array_equal(streams.training.sample(), twin.training.sample())
    assert streams.eval_process(4) is not streams.training


def test_a_given_process_fixes_the_number_of_envs():
    streams = PerEnvStreams(make_noise("white", (3, 2), seed=0), None, 2, seed=0)
    assert streams.user_process and streams.n_envs == 3
    with pytest.raises(ValueError, match=r"has 3 env streams but the training env has 5 envs"):
        streams.bind(5)
    with pytest.raises(ValueError, match=r"cannot be used with a NoiseProcess instance"):
        PerEnvStreams(make_noise("white", (3, 2), seed=0), {"x": 1}, 2, seed=0)
    with pytest.raises(ValueError, match=r"it must be \(n_envs, 4\)"):
        PerEnvStreams(make_noise("white", (3, 2), seed=0), None, 4, seed=0)


def test_the_header_of_a_written_state_passes_and_a_changed_one_fails():
    process = make_noise("perlin", (2, 3), seed=1)
    state = process.state_dict()
    training = {"kind": state["kind"], "shape": list(state["shape"]), "params": state["params"]}
    training["rng"] = state["rng"]
    assert check_header_seed({"format": 1, "seed": 7}, _bad) == 7
    checked = check_training_header(training, "perlin", {}, 3, _bad)
    assert checked["shape"] == (2, 3) and checked["params"] == process.params
    expected = expected_arrays("perlin", {}, 3, 2)
    assert {name: value.shape for name, value in state.items() if name in expected} == {
        name: shape for name, (shape, _) in expected.items()
    }
    with pytest.raises(ValueError, match=r"^bad state: the shape must be \[n_envs >= 1, 3\]"):
        check_training_header({**training, "shape": [0, 3]}, "perlin", {}, 3, _bad)
    with pytest.raises(ValueError, match=r"^bad state: its random generator state is not"):
        check_training_header({**training, "rng": {"x": 1}}, "perlin", {}, 3, _bad)
    with pytest.raises(ValueError, match=r"^bad state: the seed must be an int >= 0"):
        check_header_seed({"format": 1, "seed": True}, _bad)


class _Callback:
    """Stands for a framework's progress callback (only its identity matters)."""


def test_the_progress_reaches_training_and_evaluation_streams_also_those_made_later():
    streams = PerEnvStreams("perlin", {"k_speed": "lin_0.05_0.33"}, 2, seed=3)
    streams.bind(2)
    early = streams.eval_process(1)
    streams.set_progress(0.5)
    late = streams.eval_process(3)
    assert streams.training.k_speed == early.k_speed == late.k_speed == pytest.approx(0.19)
    saved = streams.training.state_dict()
    fresh = PerEnvStreams("perlin", {"k_speed": "lin_0.05_0.33"}, 2, seed=3)
    fresh.load_progress(saved)
    assert fresh.progress == 0.5 and fresh.eval_process(1).k_speed == pytest.approx(0.19)


def test_a_training_draw_of_a_schedule_needs_a_progress_source_a_constant_one_not():
    streams = PerEnvStreams("perlin", {"k_speed": "lin_0.05_0.33"}, 2, seed=3)
    streams.bind(2)
    with pytest.raises(ValueError, match=r"'lin_0.05_0.33' is a schedule .* pass callback="):
        streams.check_progress_source(streams.training)
    source = _Callback()
    streams.attach_progress(source)
    streams.check_progress_source(streams.training)
    streams.detach_progress(_Callback())  # another callback's end changes nothing
    streams.check_progress_source(streams.training)
    streams.detach_progress(source)
    with pytest.raises(ValueError, match="pass callback="):
        streams.check_progress_source(streams.training)
    constant = PerEnvStreams("perlin", {"k_speed": 0.1}, 2, seed=3)
    constant.bind(2)
    constant.check_progress_source(constant.training)
