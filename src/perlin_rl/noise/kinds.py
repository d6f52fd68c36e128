"""The one table of noise kinds: the names both the numpy core and the JAX noises read.

Framework-free data; `noise/registry.py` and `jax/registry.py` each map it to their classes.
"""

from __future__ import annotations

NOISE_KINDS: tuple[str, ...] = (
    "white",
    "perlin",
    "harmonic_perlin",
    "dirty_perlin",
    "pink",
    "halfbeta",
    "colored",
    "ou",
)
"""Every noise kind, in the order the registries and the CLI list them."""

NUMPY_ONLY: dict[str, str] = {}
"""Kinds without a JAX twin, each with the reason; every other kind has one with its params."""
