"""The protocol every noise kind follows: shapes, seeding, reset, state_dict, params, repr."""

import pickle

import numpy as np
import pytest

from perlin_rl.noise import NOISE_KINDS, NoiseProcess, make_noise

from .helpers import run

# Envs whose state a reset must leave alone; white noise has no per-env state to compare.
STATEFUL_KINDS = [kind for kind in NOISE_KINDS if kind != "white"]
# Short sequences so the colored kinds renew their sequences inside the tests.
SMALL = {"pink": {"seq_len": 16}, "halfbeta": {"seq_len": 16}, "colored": {"seq_len": 16}}


def build(kind, shape=(4, 3), seed=0):
    return make_noise(kind, shape, seed=seed, **SMALL.get(kind, {}))


@pytest.mark.parametrize("kind", NOISE_KINDS)
def test_sample_is_float32_of_shape(kind):
    for shape, expected in [((4, 3), (4, 3)), ((2, 3, 2), (2, 3, 2)), ((5,), (5,)), (5, (5,))]:
        proc = build(kind, shape)
        assert isinstance(proc, NoiseProcess)
        assert proc.shape == expected
        assert proc.kind == kind
        sample = proc.sample()
        assert sample.dtype == np.float32
        assert sample.shape == expected
        assert np.all(np.isfinite(sample))


@pytest.mark.parametrize("kind", NOISE_KINDS)
def test_same_seed_same_numbers_other_seed_other_numbers(kind):
    a, b, c = run(build(kind), 40), run(build(kind), 40), run(build(kind, seed=1), 40)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)
    fresh1, fresh2 = make_noise(kind, (4, 3)), make_noise(kind, (4, 3))
    assert not np.allclose(run(fresh1, 5), run(fresh2, 5))


@pytest.mark.parametrize("kind", NOISE_KINDS)
def test_params_rebuild_the_process(kind):
    proc = build(kind)
    twin = make_noise(proc.kind, proc.shape, seed=0, **proc.params)
    assert twin.params == proc.params
    assert np.array_equal(run(proc, 30), run(twin, 30))
    text = repr(proc)
    assert kind in text and "(4, 3)" in text
    for name in proc.params:
        assert f"{name}=" in text


@pytest.mark.parametrize("kind", NOISE_KINDS)
def test_state_dict_round_trip_continues_identically(kind):
    proc = build(kind)
    run(proc, 23)
    proc.reset([1])
    run(proc, 7)
    state = pickle.loads(pickle.dumps(proc.state_dict()))
    other = make_noise(kind, (4, 3), seed=12345, **proc.params)
    other.load_state_dict(state)
    for p in (proc, other):
        p.reset([0, 3])
    assert np.array_equal(run(proc, 50), run(other, 50))
    for p in (proc, other):
        p.reset()
    assert np.array_equal(run(proc, 20), run(other, 20))


def plain(value):
    if isinstance(value, dict):
        return all(isinstance(k, str) and plain(v) for k, v in value.items())
    if isinstance(value, tuple | list):
        return all(plain(v) for v in value)
    return isinstance(value, np.ndarray | str | int | float | type(None))


@pytest.mark.parametrize("kind", NOISE_KINDS)
def test_state_dict_holds_plain_values_only(kind):
    state = build(kind).state_dict()
    assert plain(state)
    assert state["kind"] == kind and state["shape"] == (4, 3)


@pytest.mark.parametrize("kind", STATEFUL_KINDS)
def test_reset_touches_only_the_envs_named(kind):
    proc, twin = build(kind), build(kind)
    run(proc, 9)
    run(twin, 9)
    proc.reset([0, 2])
    after, expected = proc.sample(), twin.sample()
    assert np.array_equal(after[[1, 3]], expected[[1, 3]])
    assert not np.any(after[[0, 2]] == expected[[0, 2]])


@pytest.mark.parametrize("kind", NOISE_KINDS)
def test_bad_reset_indices(kind):
    proc = build(kind)
    for bad in ([4], [-1], ["a"], [0.5], [True]):
        with pytest.raises(ValueError, match=r"reset indices must be env indices in \[0, 3\]"):
            proc.reset(bad)
    with pytest.raises(ValueError, match="iterable of env indices"):
        proc.reset(2)
    proc.reset([])
    proc.reset(np.array([1, 1]))
    proc.reset(i for i in (np.int64(0), 3))


@pytest.mark.parametrize("kind", NOISE_KINDS)
def test_state_dict_of_another_kind_or_shape_is_refused(kind):
    proc = build(kind)
    other_kind = "perlin" if kind != "perlin" else "white"
    with pytest.raises(ValueError, match="state_dict has kind"):
        proc.load_state_dict(build(other_kind).state_dict())
    with pytest.raises(ValueError, match=r"state_dict has shape \(4, 2\)"):
        proc.load_state_dict(build(kind, (4, 2)).state_dict())


@pytest.mark.parametrize("bad", [0, -1, 2.5, (), (3, 0), (3, -2), "3", True, (2, 1.0), None])
def test_bad_shape(bad):
    with pytest.raises(ValueError, match="shape must be a positive int"):
        make_noise("perlin", bad)


@pytest.mark.parametrize("kind", NOISE_KINDS)
def test_a_shape_beyond_memory_is_refused_before_allocating(kind):
    with pytest.raises(ValueError, match=r"holds 1,000,000,000,000 values per step; at most"):
        make_noise(kind, (10**6, 10**6))


@pytest.mark.parametrize("bad", [-1, 1.5, "0"])
def test_bad_seed(bad):
    with pytest.raises(ValueError, match="seed must be"):
        make_noise("white", 3, seed=bad)


@pytest.mark.parametrize("kind", NOISE_KINDS)
def test_process_pickles_and_continues_identically(kind):
    # SB3 pickles the action noise with the model.
    proc = build(kind)
    run(proc, 11)
    copy = pickle.loads(pickle.dumps(proc))
    assert np.array_equal(run(proc, 40), run(copy, 40))
