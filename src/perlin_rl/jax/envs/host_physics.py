"""MuJoCo's C step for a batch of states, called from a JAX program through `jax.pure_callback`.

A JAX env holds MuJoCo's whole integration state per env (qpos, qvel and the solver's warm
start) as arrays; one callback steps every env of every lane in one call on the host, so a
gymnasium env's physics, contacts included, runs inside a vmapped, scanned, jitted program.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import jax
import numpy as np


def host_call(
    fn: Callable[..., tuple[np.ndarray, ...]],
    results: tuple[jax.ShapeDtypeStruct, ...],
    *args: jax.Array,
) -> Any:
    """Call the host function `fn` from inside a JAX program, a whole vmapped batch at once.

    `fn` takes and returns numpy arrays whose first axis is the batch: under `vmap` (any
    nesting, e.g. lanes x envs) it receives every lane's and env's arguments flattened into one
    batch (`vmap_method="broadcast_all"`), so a step of all envs is one call.

    :param fn: the host function, float64 arrays (bool ones stay bool) in, arrays out
    :param results: the shape and dtype of each result for one env
    :param args: the arguments for one env (or a vmapped batch of them)
    :return: the results, in the declared dtypes
    """
    ndims = tuple(np.ndim(a) for a in args)
    return jax.pure_callback(
        functools.partial(_batched, fn, results, ndims),
        results,
        *args,
        vmap_method="broadcast_all",
    )


def _batched(
    fn: Callable[..., tuple[np.ndarray, ...]],
    results: tuple[jax.ShapeDtypeStruct, ...],
    ndims: tuple[int, ...],
    *arrays: np.ndarray,
) -> tuple[np.ndarray, ...]:
    # The results get their declared dtypes, not the inputs': jax.enable_x64 is a thread-local
    # context, and the callback runs on XLA's threads.
    n_batch = np.ndim(arrays[0]) - ndims[0]
    lead = np.shape(arrays[0])[:n_batch]
    flat = []
    for a in map(np.asarray, arrays):
        a = a.reshape(-1, *a.shape[n_batch:])
        flat.append(a if a.dtype == bool else a.astype(np.float64))
    out = fn(*flat)
    return tuple(
        np.asarray(x).reshape(tuple(lead) + tuple(spec.shape)).astype(spec.dtype)
        for x, spec in zip(out, results, strict=True)
    )
