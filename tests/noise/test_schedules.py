"""k_speed schedules: the forms, their values, their checks and errors, and k_speed_for."""

import math

import numpy as np
import pytest

from perlin_rl.noise import k_speed_for, make_noise
from perlin_rl.noise.schedules import (
    CALLABLE_FORM,
    CORRELATION_LENGTH,
    CallableKSpeed,
    LinearKSpeed,
    as_k_speed,
    training_progress,
)

from .helpers import run


def test_the_linear_form_goes_from_start_at_progress_1_to_end_at_progress_0():
    schedule = as_k_speed("lin_0.05_0.33")
    assert schedule == LinearKSpeed(0.05, 0.33)
    assert schedule.value(1.0) == 0.05
    assert schedule.value(0.0) == 0.33
    assert schedule.value(0.5) == pytest.approx(0.19, abs=1e-15)
    assert schedule.saved_form == "lin_0.05_0.33"
    assert as_k_speed(schedule.saved_form) == schedule
    # Fast to slow is a schedule too.
    assert as_k_speed("lin_0.33_0.1").value(0.0) == 0.1


def test_a_number_and_a_constant_linear_form_are_the_plain_float():
    assert as_k_speed(0.2) == 0.2 and isinstance(as_k_speed(0.2), float)
    assert as_k_speed("lin_0.33_0.33") == 0.33
    assert make_noise("perlin", 2, k_speed="lin_0.1_0.1").params["k_speed"] == 0.1


def test_a_callable_becomes_a_schedule_read_at_its_values():
    schedule = as_k_speed(lambda p: 0.05 + 0.25 * (1 - p) ** 2)
    assert isinstance(schedule, CallableKSpeed)
    assert schedule.value(1.0) == 0.05 and schedule.value(0.0) == 0.3
    assert schedule.saved_form == CALLABLE_FORM


@pytest.mark.parametrize(
    "bad",
    ["fast", "lin_0.05", "lin_0.05_0.33_0.5", "linear_0.05_0.33", "lin_a_0.33", "lin_nan_0.3", ""],
)
def test_a_bad_string_names_itself_and_the_allowed_forms(bad):
    with pytest.raises(ValueError) as raised:
        make_noise("perlin", 2, k_speed=bad)
    message = str(raised.value)
    assert "\n" not in message
    assert f"got {bad!r}" in message
    assert "lin_<start>_<end>" in message and "callable of progress_remaining" in message


def test_the_saved_form_of_a_callable_says_to_pass_it_again():
    with pytest.raises(ValueError, match="pass the callable itself again"):
        as_k_speed(CALLABLE_FORM)


@pytest.mark.parametrize(
    ("bad", "message"),
    [
        ("lin_0_0.3", "k_speed at its start .* must be > 0"),
        ("lin_0.3_-0.1", "k_speed at its end .* must be > 0"),
        ("lin_0.5_1.5", "passes the integer 1"),
        ("lin_1_0.5", "must not be an integer"),
        (lambda p: 0.3 + 0.7 * (1 - p), "progress_remaining 0 must not be an integer"),
        (lambda p: -p, "progress_remaining 1 must be > 0"),
        (lambda p: "fast", "must be a finite number"),
        (None, "k_speed must be one of"),
        (True, "k_speed must be one of"),
    ],
)
def test_schedules_whose_speeds_are_no_speeds_are_refused(bad, message):
    with pytest.raises(ValueError, match=message):
        make_noise("perlin", 2, k_speed=bad)


def test_a_harmonic_octave_may_not_pass_an_integer_either():
    make_noise("harmonic_perlin", 2, k_speed="lin_0.1_0.2", octaves=3)  # 0.4 to 0.8
    with pytest.raises(ValueError, match=r"octave 2\) 'lin_0.1_0.3' passes the integer 1"):
        make_noise("harmonic_perlin", 2, k_speed="lin_0.1_0.3", octaves=3)


def test_a_callable_that_leaves_the_speeds_between_its_ends_is_refused_when_it_gets_there():
    proc = make_noise("perlin", (1, 1), seed=0, k_speed=lambda p: 0.3 if p in (0, 1) else 1.0)
    with pytest.raises(ValueError, match=r"progress_remaining 0\.5 must not be an integer"):
        proc.set_progress(0.5)


def test_training_progress_is_sb3s_formula_held_at_zero():
    assert training_progress(0, 1000) == 1.0
    assert training_progress(250, 1000) == 0.75
    assert training_progress(1200, 1000) == 0.0


def test_k_speed_for_inverts_the_correlation_length():
    assert k_speed_for(10) == pytest.approx(CORRELATION_LENGTH / 10)
    assert k_speed_for(100) < k_speed_for(10) < k_speed_for(2)
    for bad in (0, -3, math.nan, CORRELATION_LENGTH):
        with pytest.raises(ValueError, match="correlation_steps must be"):
            k_speed_for(bad)


def test_the_process_at_k_speed_for_n_has_its_autocorrelation_cross_1_over_e_at_n():
    # 256 streams x 2000 steps at a correlation time of 12 steps; over seeds 0-3 the crossing
    # came out 11.99 to 12.03. The tolerance, 0.6 steps, is far above that spread and far
    # below the 2.4 steps a k_speed off by 20 % would move it.
    n = 12.0
    x = run(make_noise("perlin", (256, 1), seed=3, k_speed=k_speed_for(n)), 2000)[..., 0]
    rho = [np.mean(x[lag:] * x[: len(x) - lag]) / np.mean(x * x) for lag in range(16)]
    lag = next(i for i, r in enumerate(rho) if r < 1 / math.e)
    crossing = lag - 1 + (rho[lag - 1] - 1 / math.e) / (rho[lag - 1] - rho[lag])
    assert abs(crossing - n) < 0.6
