"""The kinds table: every numpy kind has its JAX twin with the same parameters, or a reason."""

import dataclasses

import pytest

from perlin_rl.noise import NOISE_KINDS
from perlin_rl.noise.kinds import NOISE_KINDS as TABLE
from perlin_rl.noise.kinds import NUMPY_ONLY
from perlin_rl.noise.registry import noise_params

jax_registry = pytest.importorskip("perlin_rl.jax.registry")


def test_the_numpy_registry_lists_the_table_in_its_order() -> None:
    assert NOISE_KINDS == TABLE
    assert set(NUMPY_ONLY) <= set(TABLE)
    assert all(reason.strip() for reason in NUMPY_ONLY.values())


@pytest.mark.parametrize("kind", TABLE)
def test_every_kind_has_a_jax_twin_with_the_same_parameters_or_a_reason(kind: str) -> None:
    if kind in NUMPY_ONLY:
        assert kind not in jax_registry.JAX_NOISE_KINDS
        return
    cls = type(jax_registry.make_jax_noise(kind, 1))
    params = [f.name for f in dataclasses.fields(cls) if f.init and f.name != "n_dims"]
    assert cls.kind == kind
    assert set(params) == set(noise_params(kind))
