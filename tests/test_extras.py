"""The extras of pyproject.toml: the JAX noises alone, one jax range in every extra with jax."""

from __future__ import annotations

import tomllib
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
EXTRAS: dict[str, list[str]] = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
    "optional-dependencies"
]


def _expanded(extra: str) -> list[Requirement]:
    """Every requirement of an extra, following perlin-rl[...] references."""
    found: list[Requirement] = []
    for line in EXTRAS[extra]:
        requirement = Requirement(line)
        if canonicalize_name(requirement.name) == "perlin-rl":
            for inner in sorted(requirement.extras):
                found += _expanded(inner)
        else:
            found.append(requirement)
    return found


def test_the_jax_extra_brings_jax_alone() -> None:
    names = {canonicalize_name(r.name) for r in _expanded("jax")}
    assert names == {"jax", "jaxlib"}
    assert not names & {"torch", "stable-baselines3", "sb3-contrib", "flax", "gymnasium"}


def test_the_trainer_has_an_extra_of_its_own_on_top_of_the_noises() -> None:
    names = {canonicalize_name(r.name) for r in _expanded("jax-trainer")}
    assert {"jax", "jaxlib", "flax", "optax", "rejax", "gymnax"} <= names


def test_every_extra_with_jax_states_the_one_range() -> None:
    want = {str(r.specifier) for r in _expanded("jax") if r.name in ("jax", "jaxlib")}
    assert len(want) == 1
    for extra in EXTRAS:
        ranges = {str(r.specifier) for r in _expanded(extra) if r.name in ("jax", "jaxlib")}
        assert ranges <= want, (extra, ranges)
