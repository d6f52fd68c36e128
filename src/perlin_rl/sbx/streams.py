"""The noise behind an sbx policy: one training stream per env, apart from evaluation's streams.

Their state travels as JSON (arrays as base64 of their bytes) and is checked when it is loaded.
"""

from __future__ import annotations

import base64
import json
from typing import Any

import numpy as np

from perlin_rl.noise.schedules import CALLABLE_FORM, CallableKSpeed, as_k_speed
from perlin_rl.noise.streams import (
    HEADER_KEYS,
    STATE_FORMAT,
    PerEnvStreams,
    check_header_seed,
    check_training_header,
    expected_arrays,
    jsonable,
)


def _bad(reason: str) -> ValueError:
    return ValueError(f"the sbx policy's noise state is invalid: {reason}")


class NoiseStreams(PerEnvStreams):
    """The exploration noise of an sbx policy, one independent stream per env of the training env.

    ``training_eps`` steps the training process (shape ``(n_envs, action_dim)``); every other
    stochastic call (a ``predict`` outside collection, an evaluation env) takes ``eval_eps``
    from a separate process of the same kind per batch size, seeded from ``seed`` and the batch
    size, so evaluation never moves the training streams. ``NoiseResetVecEnv`` restarts the
    training stream of each env at its episode end. Pickling (sbx saves its policy in the
    model's zip with cloudpickle) keeps only plain data: a JSON string, rebuilt and checked by
    ``load_state_json``; no noise object is pickled. A callable k_speed schedule is no data:
    the JSON says ``"callable"`` and the callable travels beside it in sbx's pickle (as SB3
    pickles a callable learning rate); the string form ``lin_<start>_<end>`` is plain JSON. A
    schedule takes the training's progress from ``perlin_rl.sbx.NoiseProgressCallback``.

    It takes the arguments of ``perlin_rl.noise.streams.PerEnvStreams``.
    """

    progress_callback = "perlin_rl.sbx.NoiseProgressCallback"
    # The observation the training VecEnv returned last (set by NoiseResetVecEnv): a `predict`
    # on exactly this array is the off-policy algorithm's own collection call.
    training_obs: Any = None

    def training_eps(self) -> np.ndarray:
        """Return the next step of every training stream, float32 ``(n_envs, action_dim)``."""
        if self.training is None:
            raise ValueError("the noise streams are not bound to a training env yet")
        self.check_progress_source(self.training)
        return self.training.sample()

    def eval_eps(self, batch_size: int) -> np.ndarray:
        """Return eps for a stochastic call outside collection, from its own process.

        :param batch_size: number of observations of the call
        :return: float32 ``(batch_size, action_dim)``
        """
        return self.eval_process(batch_size).sample()

    def state_json(self) -> str:
        """Return the seed and the training stream's state as one JSON string.

        :return: JSON of the format, seed, kind, shape, params, RNG state and arrays
        """
        header: dict[str, Any] = {"format": STATE_FORMAT, "seed": self.seed, "training": None}
        if self.training is not None:
            state = self.training.state_dict()
            header["training"] = {key: state[key] for key in HEADER_KEYS}
            header["arrays"] = {
                name: {
                    "dtype": value.dtype.str,
                    "shape": list(value.shape),
                    "base64": base64.b64encode(np.ascontiguousarray(value).tobytes()).decode(),
                }
                for name, value in state.items()
                if name not in HEADER_KEYS
            }
        return json.dumps(header, default=jsonable)

    def load_state_json(self, text: str) -> None:
        """Continue from a ``state_json`` of streams of the same kind and parameters.

        :param text: the JSON string
        :raises ValueError: if it is not what streams of this kind and parameters write
        """
        try:
            header = json.loads(text)
        except (TypeError, json.JSONDecodeError):
            raise _bad("it is not JSON") from None
        self.seed = seed = check_header_seed(header, _bad)
        self._eval.clear()
        training = header.get("training")
        if training is None:
            self.training = None
            self.load_progress(None)
            return
        state = self._decode_training(training, header.get("arrays"))
        self.load_progress(state)
        process = self._make(state["shape"], seed)
        process.load_state_dict(state)
        self.training = process

    def _decode_training(self, training: Any, arrays: Any) -> dict[str, Any]:
        state = check_training_header(training, self.kind, self.params, self.action_dim, _bad)
        expected = expected_arrays(self.kind, self.params, self.action_dim, state["shape"][0])
        if not isinstance(arrays, dict) or sorted(arrays) != sorted(expected):
            got = sorted(arrays) if isinstance(arrays, dict) else arrays
            raise _bad(f"expected arrays {sorted(expected)}, got {got!r:.80}")
        for name, (want_shape, want_dtype) in expected.items():
            entry = arrays[name]
            try:
                raw = base64.b64decode(entry["base64"], validate=True)
                ok = entry["dtype"] == want_dtype.str and tuple(entry["shape"]) == want_shape
            except (TypeError, KeyError, ValueError):
                raise _bad(f"array {name!r} is not dtype, shape and base64") from None
            if not ok or len(raw) != int(np.prod(want_shape)) * want_dtype.itemsize:
                raise _bad(f"array {name!r} must be {want_dtype} of shape {want_shape}")
            state[name] = np.frombuffer(raw, dtype=want_dtype).reshape(want_shape).copy()
        return state

    def __getstate__(self) -> dict[str, Any]:
        params = dict(self.params)
        k_speed = params.get("k_speed")
        schedule = as_k_speed(k_speed) if callable(k_speed) else None
        if isinstance(schedule, CallableKSpeed):
            params["k_speed"] = CALLABLE_FORM
        data = {
            "kind": self.kind,
            "params_json": json.dumps(params, default=jsonable),
            "action_dim": self.action_dim,
            "state_json": self.state_json(),
        }
        if isinstance(schedule, CallableKSpeed):
            data["k_speed_callable"] = schedule.fn
        return data

    def __setstate__(self, data: dict[str, Any]) -> None:
        params = json.loads(data["params_json"])
        if params.get("k_speed") == CALLABLE_FORM:
            if not callable(data.get("k_speed_callable")):
                raise _bad("its k_speed is a callable schedule, which the saved data does not hold")
            params["k_speed"] = data["k_speed_callable"]
        self.__init__(str(data["kind"]), params, int(data["action_dim"]), 0)  # type: ignore[misc]
        self.load_state_json(data["state_json"])
