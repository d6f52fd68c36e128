"""The noise streams' state in a policy's ``state_dict``: plain tensors and JSON, checked on load.

Nothing is unpickled, so ``torch.load(weights_only=True)`` of a crafted ``policy.pth`` runs no code.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import torch as th

from perlin_rl.noise import make_noise
from perlin_rl.sb3.streams import NoiseStreams

STATE_FORMAT = 1
# torch has no unsigned 64-bit arithmetic worth relying on: such arrays travel as their bits.
_SIGNED = {np.dtype(np.uint64): np.dtype(np.int64), np.dtype(np.uint32): np.dtype(np.int32)}
_HEADER_KEYS = ("kind", "shape", "params", "rng")


def _bad(reason: str) -> ValueError:
    return ValueError(f"the policy's noise state is invalid: {reason}")


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not JSON-able")


def encode_streams_state(streams: NoiseStreams) -> dict[str, Any]:
    """Return the streams' state as ``{"json": header, "array.<name>": tensor, ...}``.

    :param streams: the policy's streams
    :return: a dict of one JSON string (format, seed, kind, shape, params, RNG state) and one
        tensor per array of the training process
    """
    state = streams.state_dict()
    training = state["training"]
    header: dict[str, Any] = {"format": STATE_FORMAT, "seed": state["seed"], "training": None}
    tensors: dict[str, th.Tensor] = {}
    if training is not None:
        header["training"] = {key: training[key] for key in _HEADER_KEYS}
        for name, value in training.items():
            if name not in _HEADER_KEYS:
                array = np.ascontiguousarray(value)
                tensors[f"array.{name}"] = th.from_numpy(
                    array.view(_SIGNED.get(array.dtype, array.dtype)).copy()
                )
    return {"json": json.dumps(header, default=_jsonable), **tensors}


def decode_streams_state(extra: Any, streams: NoiseStreams) -> dict[str, Any]:
    """Check a state written by ``encode_streams_state`` against the streams and decode it.

    :param extra: the ``_extra_state`` entry of a loaded ``state_dict``
    :param streams: the streams that will load it (their kind, parameters and action size)
    :return: a dict for ``NoiseStreams.load_state_dict``
    :raises ValueError: if anything is not what these streams wrote (an older perlin-rl's
        pickled state included, which is refused rather than unpickled)
    """
    if not isinstance(extra, dict) or not isinstance(extra.get("json"), str):
        raise _bad(
            f"expected a dict of JSON and tensors (perlin-rl's format {STATE_FORMAT}), got "
            f"{type(extra).__name__}; a model saved before this format holds a pickle, which is "
            "not loaded: retrain it or load its weights without the noise state"
        )
    try:
        header = json.loads(extra["json"])
    except json.JSONDecodeError as error:
        raise _bad(f"its header is not JSON ({error.msg})") from None
    if not isinstance(header, dict) or header.get("format") != STATE_FORMAT:
        raise _bad(f"expected format {STATE_FORMAT}, got {header!r:.80}")
    seed = header.get("seed")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise _bad(f"the seed must be an int >= 0, got {seed!r:.80}")
    training = header.get("training")
    arrays = {key.removeprefix("array."): value for key, value in extra.items() if key != "json"}
    if training is None:
        if arrays:
            raise _bad(f"arrays {sorted(arrays)} without a training process")
        return {"seed": seed, "training": None}
    return {"seed": seed, "training": _decode_training(training, arrays, streams)}


def _decode_training(
    training: Any, arrays: dict[str, Any], streams: NoiseStreams
) -> dict[str, Any]:
    if not isinstance(training, dict) or sorted(training) != sorted(_HEADER_KEYS):
        raise _bad(f"the training process must hold exactly {', '.join(_HEADER_KEYS)}")
    # The streams' process, with every parameter (defaults included) as its state names them.
    params = make_noise(streams.kind, (1, streams.action_dim), seed=0, **streams.params).params
    if training["kind"] != streams.kind or training["params"] != _as_json(params):
        raise _bad(
            f"it is of noise {training['kind']!r:.40} with {training['params']!r:.120}; this "
            f"policy's noise is {streams.kind!r} with {_as_json(params)!r}"
        )
    shape = training["shape"]
    if (
        not isinstance(shape, list)
        or len(shape) != 2
        or not all(isinstance(n, int) and not isinstance(n, bool) for n in shape)
        or shape[0] < 1
        or shape[1] != streams.action_dim
    ):
        raise _bad(f"the shape must be [n_envs >= 1, {streams.action_dim}], got {shape!r:.80}")
    try:
        np.random.default_rng().bit_generator.state = training["rng"]
    except (TypeError, ValueError, KeyError):
        raise _bad("its random generator state is not a PCG64 state") from None
    # Equal to the streams' own (checked above); theirs keep the Python types JSON loses.
    state = {**training, "shape": tuple(shape), "params": params}
    expected = _expected_arrays(streams, shape[0])
    if sorted(arrays) != sorted(expected):
        raise _bad(f"expected arrays {sorted(expected)}, got {sorted(arrays)}")
    for name, (want_shape, want_dtype) in expected.items():
        tensor = arrays[name]
        stored = _SIGNED.get(want_dtype, want_dtype)
        if not isinstance(tensor, th.Tensor) or tensor.dtype != _torch_dtype(stored):
            raise _bad(f"array {name!r} must be a tensor of {stored}, got {tensor!r:.80}")
        if tuple(tensor.shape) != want_shape:
            raise _bad(f"array {name!r} must have shape {want_shape}, got {tuple(tensor.shape)}")
        state[name] = tensor.cpu().numpy().view(want_dtype).copy()
    return state


def _expected_arrays(
    streams: NoiseStreams, n_envs: int
) -> dict[str, tuple[tuple[int, ...], np.dtype]]:
    """Return each array's shape and dtype for ``n_envs`` envs, from processes of 1 and 2 envs.

    Tiny processes, so a claimed ``n_envs`` costs nothing before the arrays are checked.
    """
    one, two = (
        make_noise(streams.kind, (n, streams.action_dim), seed=0, **streams.params).state_dict()
        for n in (1, 2)
    )
    expected = {}
    for name, value in one.items():
        if name in _HEADER_KEYS:
            continue
        shape = tuple(
            n_envs if a != b else a for a, b in zip(value.shape, two[name].shape, strict=True)
        )
        expected[name] = (shape, value.dtype)
    return expected


def _torch_dtype(dtype: np.dtype) -> th.dtype:
    return th.from_numpy(np.empty(0, dtype)).dtype


def _as_json(value: Any) -> Any:
    return json.loads(json.dumps(value, default=_jsonable))
