"""Build any noise process by name: the one place that lists the explorations and their params.

The noise kinds that `make_noise` builds plus gSDE (SB3's own); trainers, configs, presets and
the CLI check a kind with `check_exploration`. `proc.kind` and `proc.params` rebuild a process.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from typing import Any

from perlin_rl.noise.base import NoiseProcess
from perlin_rl.noise.choices import check_choice
from perlin_rl.noise.colored import ColoredNoise, HalfBetaNoise, PinkNoise
from perlin_rl.noise.compositions import DirtyPerlinNoise, HarmonicPerlinNoise
from perlin_rl.noise.kinds import NOISE_KINDS
from perlin_rl.noise.ou import OUNoise
from perlin_rl.noise.perlin_process import PerlinNoise
from perlin_rl.noise.white import WhiteNoise

_BY_KIND: dict[str, type[NoiseProcess]] = {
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
# In the order of the kinds table (`noise/kinds.py`), the one list of names.
_CLASSES: dict[str, type[NoiseProcess]] = {kind: _BY_KIND[kind] for kind in NOISE_KINDS}
GSDE = "gsde"
"""SB3's generalised state-dependent exploration: not a noise process, an exploration kind."""
GSDE_PARAMS: tuple[str, ...] = ("sde_sample_freq",)
"""gSDE's parameters: the steps between two resamplings of its matrix (-1: once a rollout)."""
DEFAULT_SDE_SAMPLE_FREQ = -1
"""SB3's default `sde_sample_freq`: one exploration matrix per rollout."""
EXPLORATIONS: tuple[str, ...] = (*NOISE_KINDS, GSDE)
"""Every exploration a model or a run accepts: the noise kinds, then gSDE."""


def noise_params(kind: str) -> tuple[str, ...]:
    """Return the names of the keyword parameters that the noise `kind` accepts.

    :param kind: one of NOISE_KINDS
    :return: the parameter names, in signature order
    """
    _check_kind(kind, NOISE_KINDS)
    names = inspect.signature(_CLASSES[kind].__init__).parameters
    return tuple(name for name in names if name not in ("self", "shape", "seed"))


def exploration_params(kind: str) -> tuple[str, ...]:
    """Return the names of the keyword parameters of an exploration (a noise kind or gSDE).

    :param kind: one of EXPLORATIONS
    :return: the parameter names, in signature order
    """
    return GSDE_PARAMS if kind == GSDE else noise_params(kind)


def check_exploration(
    kind: str, kwargs: Mapping[str, Any] | None = None, noise_only: bool = False
) -> None:
    """Check an exploration kind, the names of its parameters and their values.

    The one check (and the one wording) of every layer: `make_noise`, the SB3 policies and
    `make_model`, the run configs. Values are checked by building a one-step process.

    :param kind: one of EXPLORATIONS (of NOISE_KINDS if `noise_only`)
    :param kwargs: the parameters of the kind
    :param noise_only: refuse gSDE, which no noise process implements
    :raises ValueError: naming the bad kind, parameter or value and the allowed ones
    """
    check_param_names(kind, kwargs or {}, NOISE_KINDS if noise_only else EXPLORATIONS)
    if kind == GSDE:
        freq = (kwargs or {}).get("sde_sample_freq", DEFAULT_SDE_SAMPLE_FREQ)
        if isinstance(freq, bool) or not isinstance(freq, int):
            raise ValueError(f"sde_sample_freq of 'gsde' must be an int, got {freq!r}")
        return
    try:
        _CLASSES[kind]((1, 1), 0, **(kwargs or {}))
    except TypeError as error:
        raise ValueError(f"bad parameters of noise {kind!r}: {error}") from None


def _check_kind(kind: str, kinds: tuple[str, ...]) -> None:
    check_choice("noise", kind, kinds)


def check_param_names(kind: str, kwargs: Mapping[str, Any], kinds: tuple[str, ...]) -> None:
    """Check that ``kind`` is one of ``kinds`` and takes every keyword of ``kwargs``.

    :param kind: the kind asked for
    :param kwargs: its keyword parameters
    :param kinds: the kinds the caller builds (the JAX registry passes its own)
    :raises ValueError: naming the bad kind or parameter, "choose one of: ..." the allowed
    """
    _check_kind(kind, kinds)
    allowed = exploration_params(kind)
    unknown = [name for name in kwargs if name not in allowed]
    if unknown:
        named = ", ".join(map(repr, unknown))
        if not allowed:
            raise ValueError(f"noise {kind!r} does not take {named}; it takes no parameters")
        raise ValueError(
            f"noise {kind!r} does not take {named}; choose one of: {', '.join(allowed)}"
        )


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
    check_param_names(kind, kwargs, NOISE_KINDS)
    return _CLASSES[kind](shape, seed, **kwargs)
