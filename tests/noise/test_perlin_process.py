"""The Perlin process: N(0, 1) marginals, smoothness knob, independent streams, resets."""

import hashlib
import itertools
import math

import numpy as np
import pytest
from scipy import stats

from perlin_rl.noise import make_noise, perlin
from perlin_rl.noise.lines import line_points, line_values
from perlin_rl.noise.normalize import get_normalizer

from .helpers import lag1, run


def test_values_are_normalised_perlin_on_the_lines():
    proc = make_noise("perlin", (3, 4), seed=0, k_speed=0.2)
    seeds = proc.state_dict()["episode_seeds"][:, 0]
    values = run(proc, 100)
    c1 = get_normalizer("poly", math.pi - 3).coefficients[0]
    for env in range(3):
        expected = c1 * perlin(line_points(np.arange(100), 0.2, math.pi - 3, 4), int(seeds[env]))
        # float32 results of magnitude < 4: rounding below 1e-5 relative.
        assert np.max(np.abs(values[:, env] - expected)) < 1e-4


def test_pooled_mean_zero_std_one():
    # 64 streams x 2000 steps; Perlin values are independent beyond two lattice cells (6 steps
    # at k_speed 0.33), so n_eff >= 128000 / 7 = 18000: sd of the mean <= 0.0075, of the std
    # <= sqrt(2 / 18000) / 2 = 0.0053. Tolerances 0.04 and 0.03 are > 5 sd.
    x = run(make_noise("perlin", (16, 4), seed=0), 2000)
    assert abs(x.mean()) < 0.04
    assert abs(x.std() - 1) < 0.03


def test_quantile_marginal_is_standard_normal():
    # 384000 samples, n_eff >= 55000 by the argument above: the KS statistic's sampling sd
    # is about 0.9 / sqrt(55000) = 0.004, so the bound 0.01 holds with margin.
    x = run(make_noise("perlin", (32, 4), seed=0, normalize="quantile"), 3000)
    assert stats.kstest(x.ravel().astype(np.float64), "norm").statistic < 0.01


def test_lag1_autocorrelation_rises_as_k_speed_falls():
    speeds = [0.7, 0.33, 0.1, 0.03]
    rho = [lag1(run(make_noise("perlin", (16, 4), seed=1, k_speed=k), 600)) for k in speeds]
    assert all(a < b for a, b in itertools.pairwise(rho))
    assert rho[-1] > 0.95


def test_env_streams_and_dimensions_are_uncorrelated():
    # 32 streams (8 envs x 4 dims) of 4000 steps. A pair's correlation has sd
    # sqrt(sum_k rho(k)^2 / T) <= sqrt(13 / 4000) = 0.057 (rho vanishes beyond lag 6), so each
    # |r| < 0.3 (5 sd); the mean of the 496 pairs has sd <= 0.057 / sqrt(496) = 0.0026.
    x = run(make_noise("perlin", (8, 4), seed=2), 4000).reshape(4000, 32)
    corr = np.corrcoef(x.T)[np.triu_indices(32, 1)]
    assert np.max(np.abs(corr)) < 0.3
    assert abs(corr.mean()) < 0.013


def test_reset_restarts_only_the_envs_named_and_keeps_the_others_identical():
    proc, twin = make_noise("perlin", (4, 3), seed=3), make_noise("perlin", (4, 3), seed=3)
    run(proc, 50)
    run(twin, 50)
    proc.reset([0, 2])
    state = proc.state_dict()
    assert np.array_equal(state["steps"], [0, 50, 0, 50])
    after, expected = run(proc, 5000), run(twin, 5000)
    assert np.array_equal(after[:, [1, 3]], expected[:, [1, 3]])
    assert not np.allclose(after[:, [0, 2]], expected[:, [0, 2]])
    # A restarted env plays the stream of its new seed from t = 0.
    fresh = make_noise("perlin", (4, 3), seed=99)
    fresh.load_state_dict(
        {
            **fresh.state_dict(),
            "episode_seeds": state["episode_seeds"],
            "steps": np.zeros(4, dtype=np.int64),
        }
    )
    assert np.array_equal(run(fresh, 5000)[:, 0], after[:, 0])


def test_samples_handed_out_stay_valid():
    proc = make_noise("perlin", (1, 1), seed=4)
    first = proc.sample()
    value = first.copy()
    for _ in range(10_000):
        proc.sample()
    proc.reset()
    assert np.array_equal(first, value)


def test_bad_parameters():
    for bad in (0, -0.1, math.inf, math.nan, "fast", None):
        with pytest.raises(ValueError, match="k_speed must be"):
            make_noise("perlin", 3, k_speed=bad)
    for bad in (1, 2.0):
        with pytest.raises(ValueError, match="k_speed must not be an integer"):
            make_noise("perlin", 3, k_speed=bad)
    with pytest.raises(ValueError, match="k_offset must not be an integer"):
        make_noise("perlin", 3, k_offset=2)
    with pytest.raises(
        ValueError, match="unknown normalize 'gauss'; choose one of: poly, quantile"
    ):
        make_noise("perlin", 3, normalize="gauss")


def test_constant_normalize_divides_by_pi_over_20():
    proc = make_noise("perlin", (2, 3), seed=4, normalize="constant", field="perlin-noise")
    seeds = proc.state_dict()["episode_seeds"][:, 0]
    raw = line_values(seeds, np.zeros(2, np.int64), 50, 0.33, math.pi - 3, 3, "perlin-noise")
    np.testing.assert_allclose(run(proc, 50), raw / (math.pi / 20), rtol=1e-6)


def test_package_field_with_constant_normalize_has_the_package_variance():
    # 64 streams x 2000 steps, n_eff >= 18000 (see above): sd of the variance about 0.015.
    # The package's value is 0.97 (tests/noise/test_fields.py); the paper field's is 1.40.
    x = run(make_noise("perlin", (16, 4), seed=5, normalize="constant", field="perlin-noise"), 2000)
    assert abs(x.var() - 0.97) < 0.06
    y = run(make_noise("perlin", (16, 4), seed=5, normalize="constant"), 2000)
    assert abs(y.var() - 1.40) < 0.08


@pytest.mark.parametrize("normalize", ["poly", "quantile"])
def test_fitted_normalisers_of_the_package_field_give_unit_variance(normalize):
    x = run(make_noise("perlin", (16, 4), seed=6, normalize=normalize, field="perlin-noise"), 2000)
    assert abs(x.mean()) < 0.04
    assert abs(x.std() - 1) < 0.03


@pytest.mark.parametrize("kind", ["perlin", "harmonic_perlin", "dirty_perlin"])
def test_restart_never_ignores_resets_and_runs_one_step_counter(kind):
    proc = make_noise(kind, (3, 2), seed=7, restart="never")
    twin = make_noise(kind, (3, 2), seed=7, restart="never")
    first = run(proc, 40)
    proc.reset([1])
    proc.reset()
    assert np.array_equal(proc.state_dict()["steps"], [40, 40, 40])
    np.testing.assert_array_equal(np.concatenate([first, run(proc, 60)]), run(twin, 100))
    with pytest.raises(ValueError, match="reset indices"):
        proc.reset([5])
    # Without the option a reset restarts, so the option changes something.
    episodic = make_noise(kind, (3, 2), seed=7)
    run(episodic, 40)
    episodic.reset([1])
    assert np.array_equal(episodic.state_dict()["steps"], [40, 0, 40])


def test_restart_never_state_round_trips():
    proc = make_noise("perlin", (2, 2), seed=8, restart="never", field="perlin-noise")
    run(proc, 30)
    state = proc.state_dict()
    clone = make_noise("perlin", (2, 2), seed=0, **proc.params)
    clone.load_state_dict(state)
    np.testing.assert_array_equal(run(clone, 20), run(proc, 20))
    with pytest.raises(ValueError, match="state_dict has params"):
        make_noise("perlin", (2, 2), seed=0).load_state_dict(state)


def test_unknown_restart_names_the_modes():
    with pytest.raises(ValueError, match="unknown restart 'always'; choose one of: episode, never"):
        make_noise("perlin", 2, restart="always")


def _episodes(kind, params, progress=None, steps=300):
    # 3 envs x 2 dims, seed 7, resets at steps 40, 95, 130 and 260; `progress` maps a step to
    # the progress_remaining set before it.
    proc = make_noise(kind, (3, 2), seed=7, **params)
    rows = []
    for t in range(steps):
        if progress and t in progress:
            proc.set_progress(progress[t])
        rows.append(proc.sample().copy())
        if t in (40, 95, 130, 260):
            proc.reset([0] if t % 2 == 0 else [1, 2])
    return np.stack(rows), proc


# sha256 (first 16 hex digits) of `_episodes`'s float32 bytes, made by the code before k_speed
# schedules existed (commit 5cc6c86).
BEFORE_SCHEDULES = [
    ("perlin", {"k_speed": 0.33}, "a9038b78f2a7eecc"),
    ("perlin", {"k_speed": 0.05, "normalize": "quantile"}, "68f58b11626e2c31"),
    ("harmonic_perlin", {"octaves": 3, "k_speed": 0.1}, "069374e5a1d8ab6c"),
    ("dirty_perlin", {"k_speed": 0.2}, "105d801feb5b7046"),
    (
        "perlin",
        {"k_speed": 0.33, "restart": "never", "lines": "shared", "field": "perlin-noise"},
        "5d576aa33cf9403b",
    ),
]


@pytest.mark.parametrize(("kind", "params", "digest"), BEFORE_SCHEDULES)
def test_a_constant_k_speed_gives_the_numbers_of_before_schedules_bit_for_bit(kind, params, digest):
    x, _ = _episodes(kind, params)
    assert hashlib.sha256(x.tobytes()).hexdigest()[:16] == digest
    # The same speed as a constant schedule, told the progress at every rollout: still equal.
    speed = params["k_speed"]
    same, _ = _episodes(
        kind, {**params, "k_speed": lambda p: speed}, {t: 1 - t / 300 for t in range(0, 300, 64)}
    )
    assert hashlib.sha256(same.tobytes()).hexdigest()[:16] == digest


def test_a_speed_change_goes_on_from_where_the_noise_is():
    # 512 streams, 0.05 -> 0.33 at step 100. Mean squared step-to-step change: about 0.024 at
    # 0.05 and 0.89 at 0.33 (2 (1 - lag-1)); restarting the line at 100 x 0.33 would make the
    # values at 99 and 100 independent (2). The step 99 -> 100 is still at the old speed.
    proc = make_noise("perlin", (512, 1), seed=1, k_speed="lin_0.05_0.33")
    before = run(proc, 100)
    proc.set_progress(0.0)
    after = run(proc, 100)
    x = np.concatenate([before, after])[..., 0]
    step = np.mean(np.diff(x, axis=0) ** 2, axis=1)
    assert step[99] < 0.05
    assert abs(np.mean(step[100:]) - 0.89) < 0.05
    assert step[99] < np.mean(step[100:])
    # Positions: the running sum of the speeds, 100 x 0.05 at the change.
    state = proc.state_dict()
    np.testing.assert_array_equal(state["origin"], np.full(512, 100 * 0.05))
    np.testing.assert_array_equal(state["origin_step"], np.full(512, 100))


def test_a_schedule_keeps_the_unit_variance_at_every_speed():
    # 64 streams x 3000 steps through 0.05 -> 0.5 in 10 rollouts; n_eff >= 192000 / 21 (the
    # correlation time at 0.05 is 8 steps): sd of the std about 0.008, tolerance 0.04.
    proc = make_noise("perlin", (64, 1), seed=2, k_speed="lin_0.05_0.5")
    chunks = []
    for rollout in range(10):
        proc.set_progress(1 - rollout / 10)
        chunks.append(run(proc, 300))
    x = np.concatenate(chunks)
    assert abs(x.mean()) < 0.04 and abs(x.std() - 1) < 0.04


def test_a_restart_starts_the_position_at_zero_at_the_current_speed():
    proc = make_noise("perlin", (2, 3), seed=3, k_speed="lin_0.05_0.33")
    run(proc, 50)
    proc.set_progress(0.5)
    run(proc, 20)
    proc.reset([1])
    state = proc.state_dict()
    assert state["origin"][1] == 0 and state["origin_step"][1] == 0 and state["steps"][1] == 0
    assert state["origin"][0] == 50 * 0.05 and state["steps"][0] == 70
    seeds = state["episode_seeds"][:, 0]
    expected = line_values(seeds[1:], np.zeros(1, np.int64), 5, 0.19, math.pi - 3, 3)
    c1 = get_normalizer("poly", math.pi - 3).coefficients[0]
    np.testing.assert_allclose(run(proc, 5)[:, 1], c1 * expected[:, 0], rtol=1e-6)


@pytest.mark.parametrize("kind", ["perlin", "harmonic_perlin", "dirty_perlin"])
def test_a_schedules_state_round_trips(kind):
    params = {"k_speed": "lin_0.05_0.2"}
    proc = make_noise(kind, (3, 2), seed=4, **params)
    run(proc, 30)
    proc.set_progress(0.4)
    run(proc, 17)
    proc.reset([2])
    clone = make_noise(kind, (3, 2), seed=0, **proc.params)
    clone.load_state_dict(proc.state_dict())
    assert clone.k_speed == proc.k_speed == pytest.approx(0.14)
    np.testing.assert_array_equal(run(clone, 40), run(proc, 40))
    with pytest.raises(ValueError, match="state_dict has params"):
        make_noise(kind, (3, 2), seed=0, k_speed=0.05).load_state_dict(proc.state_dict())


def test_progress_outside_0_1_is_refused_and_a_constant_speed_ignores_it():
    proc = make_noise("perlin", (1, 2), seed=0)
    proc.set_progress(0.3)
    assert proc.k_speed == 0.33 and not proc.follows_progress
    for bad in (-0.1, 1.5, math.nan, "half", True):
        with pytest.raises(ValueError, match="progress_remaining must be a number in"):
            proc.set_progress(bad)
