"""Build any noise process by name: the one place that lists the kinds `make_noise` accepts.

Trainers, configs and the CLI use these names; `proc.kind` and `proc.params` rebuild a process.
"""

from __future__ import annotations

import inspect
from typing import Any

from perlin_rl.noise.base import NoiseProcess
from perlin_rl.noise.colored import ColoredNoise, HalfBetaNoise, PinkNoise
from perlin_rl.noise.compositions import DirtyPerlinNoise, HarmonicPerlinNoise
from perlin_rl.noise.ou import OUNoise
from perlin_rl.noise.perlin_process import PerlinNoise
from perlin_rl.noise.white import WhiteNoise

_CLASSES: dict[str, type[NoiseProcess]] = {
    cls.kind: cls
    for cls in (
        WhiteNoise,
        PerlinNoise,
        HarmonicPerlinNoise,
        DirtyPerlinNoise,
        PinkNoise,
        HalfBetaNoise,
        ColoredNoise,
        OUNoise,
    )
}

NOISE_KINDS: tuple[str, ...] = tuple(_CLASSES)


def noise_params(kind: str) -> tuple[str, ...]:
    """Return the names of the keyword parameters that the noise `kind` accepts.

    :param kind: one of NOISE_KINDS
    :return: the parameter names, in signature order
    """
    cls = _noise_class(kind)
    names = inspect.signature(cls.__init__).parameters
    return tuple(name for name in names if name not in ("self", "shape", "seed"))


def _noise_class(kind: str) -> type[NoiseProcess]:
    if kind not in _CLASSES:
        raise ValueError(f"unknown noise {kind!r}; choose one of: {', '.join(NOISE_KINDS)}")
    return _CLASSES[kind]


def make_noise(
    kind: str, shape: int | tuple[int, ...], seed: int | None = None, **kwargs: Any
) -> NoiseProcess:
    """Build the noise process `kind` of `shape` (env axis first).

    :param kind: one of NOISE_KINDS
    :param shape: an int (one env) or a tuple of positive ints, env axis first
    :param seed: seed of the process (None = fresh entropy)
    :param kwargs: the parameters of that kind (see `noise_params(kind)`)
    :return: the process; `make_noise(p.kind, p.shape, seed, **p.params)` rebuilds it
    """
    cls = _noise_class(kind)
    allowed = noise_params(kind)
    unknown = [name for name in kwargs if name not in allowed]
    if unknown:
        accepted = ", ".join(allowed) if allowed else "none"
        raise ValueError(
            f"noise {kind!r} does not take {', '.join(map(repr, unknown))}; it accepts: {accepted}"
        )
    return cls(shape, seed, **kwargs)
