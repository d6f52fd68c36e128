"""The noise streams' state in a policy's ``state_dict``: plain tensors and JSON, checked on load.

Nothing is unpickled, so ``torch.load(weights_only=True)`` of a crafted ``policy.pth`` runs no code.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import torch as th

from perlin_rl.noise.streams import (
    HEADER_KEYS,
    STATE_FORMAT,
    check_header_seed,
    check_training_header,
    expected_arrays,
    jsonable,
)
from perlin_rl.sb3.streams import NoiseStreams

# torch has no unsigned 64-bit arithmetic worth relying on: such arrays travel as their bits.
_SIGNED = {np.dtype(np.uint64): np.dtype(np.int64), np.dtype(np.uint32): np.dtype(np.int32)}


def _bad(reason: str) -> ValueError:
    return ValueError(f"the policy's noise state is invalid: {reason}")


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
        header["training"] = {key: training[key] for key in HEADER_KEYS}
        for name, value in training.items():
            if name not in HEADER_KEYS:
                array = np.ascontiguousarray(value)
                tensors[f"array.{name}"] = th.from_numpy(
                    array.view(_SIGNED.get(array.dtype, array.dtype)).copy()
                )
    return {"json": json.dumps(header, default=jsonable), **tensors}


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
    seed = check_header_seed(header, _bad)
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
    state = check_training_header(training, streams.kind, streams.params, streams.action_dim, _bad)
    expected = expected_arrays(streams.kind, streams.params, streams.action_dim, state["shape"][0])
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


def _torch_dtype(dtype: np.dtype) -> th.dtype:
    return th.from_numpy(np.empty(0, dtype)).dtype
