"""MuJoCo's C step for a batch of states, called from a JAX program through `jax.pure_callback`.

A JAX env holds MuJoCo's whole integration state per env (qpos, qvel and the solver's warm
start) as arrays; one callback steps every env of every lane in one call on the host, so a
gymnasium env's physics, contacts included, runs inside a vmapped, scanned, jitted program.
Under `train_many`'s shard_map each device calls with its own lanes, to a host function of its
own, so one device's host step runs while another device computes its policy.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable
from typing import Any

import jax
import numpy as np

from perlin_rl.jax.base import device_index

HostFunction = Callable[..., tuple[np.ndarray, ...]]
"""Numpy arrays whose first axis is the batch in, arrays with the same rows out."""


def device_share(workers: int | None = None) -> int:
    """Return one local device's part of `workers` host processes (at least 1).

    Each device steps its own lanes' envs in processes of its own, so the processes of all
    devices together are about `workers`.

    :param workers: the host processes of the whole program; None: one per core this process
        may run on (as `one_xla_device_per_core` counts them)
    """
    if workers is None:
        workers = len(os.sched_getaffinity(0))
    return max(1, workers // jax.local_device_count())


def calling_device(device: np.ndarray) -> int:
    """Return the index of the device that made a host call, from its `device_index` argument.

    :param device: the callback's `device_index()` argument, broadcast over the call's batch
    """
    return int(np.ravel(device)[0])


def host_call(
    host_function: Callable[[int], HostFunction],
    results: tuple[jax.ShapeDtypeStruct, ...],
    *args: jax.Array,
) -> Any:
    """Call a host function from inside a JAX program, a device's whole vmapped batch at once.

    The function takes and returns numpy arrays whose first axis is the batch: under `vmap`
    (any nesting, e.g. lanes x envs) it receives every lane's and env's arguments flattened
    into one batch (`vmap_method="broadcast_all"`), so a step of all envs is one call. Each
    device calls its own function, `host_function(device)`.

    :param host_function: the host function of a device index; float64 arrays (bool ones stay
        bool) in, arrays out
    :param results: the shape and dtype of each result for one env
    :param args: the arguments for one env (or a vmapped batch of them)
    :return: the results, in the declared dtypes
    """
    ndims = tuple(np.ndim(a) for a in args)
    return jax.pure_callback(
        functools.partial(_batched, host_function, results, ndims),
        results,
        device_index(),
        *args,
        vmap_method="broadcast_all",
    )


def _batched(
    host_function: Callable[[int], HostFunction],
    results: tuple[jax.ShapeDtypeStruct, ...],
    ndims: tuple[int, ...],
    device: np.ndarray,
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
    out = host_function(calling_device(device))(*flat)
    return tuple(
        np.asarray(x).reshape(tuple(lead) + tuple(spec.shape)).astype(spec.dtype)
        for x, spec in zip(out, results, strict=True)
    )
