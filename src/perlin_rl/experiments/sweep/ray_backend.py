"""The Ray backend: runs as Ray tasks on a cluster, or on a local Ray bound to 127.0.0.1.

Ray is imported only when this backend is built; `check_ray_address` needs no Ray at all.
"""

from __future__ import annotations

import os
import socket
from pathlib import Path
from types import ModuleType
from typing import Any
from urllib.parse import urlsplit

from perlin_rl.experiments.config.run_config import RunConfig
from perlin_rl.experiments.sweep.execution import Outcome, RunFn, execute

RAY_CONNECT_TIMEOUT = 3.0
# What a gRPC (HTTP/2) client sends first, then an empty SETTINGS frame; an HTTP/2 server
# answers with a SETTINGS frame of its own (RFC 9113, 3.4). Ray's GCS and client server are
# gRPC servers.
_HTTP2_PREFACE = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n" + bytes([0, 0, 0, 4, 0, 0, 0, 0, 0])
_SETTINGS_FRAME = 4
LOOPBACK = "127.0.0.1"
# Ray on Linux swaps 127.0.0.1 for the host's network address (and its servers then listen on
# every interface) unless this switch of its own, read once when ray is imported, is off.
_RAY_CLUSTER_SWITCH = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"


def check_ray_address(address: str, timeout: float = RAY_CONNECT_TIMEOUT) -> None:
    """Check that a Ray server answers at an address, quickly and quietly, before `ray.init`.

    :param address: "auto", "host:port" (a cluster's GCS) or "ray://host:port" (Ray client)
    :param timeout: seconds to wait for a TCP connection, and then for the server's reply
    :raises ValueError: if the address is malformed, nothing answers there, or what answers
        does not speak gRPC (the protocol of Ray's servers)
    """
    if address == "auto":
        return
    parts = urlsplit(address if "://" in address else f"ray://{address}")
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        host, port = None, None
    if not host or port is None:
        raise ValueError(f"bad Ray address {address!r}; use host:port, ray://host:port or auto")
    try:
        connection = socket.create_connection((host, port), timeout=timeout)
    except OSError as error:
        reason = error.strerror or type(error).__name__
        raise ValueError(f"Ray address {address!r} does not answer ({reason})") from None
    # Asked here, quietly: ray.init retries a port that is not Ray's for about 20 s, printing
    # a warning a second.
    with connection:
        try:
            connection.sendall(_HTTP2_PREFACE)
            header = _read_exactly(connection, 9)
        except OSError:  # a timeout, or the listener closed on us
            header = b""
    if len(header) < 9 or header[3] != _SETTINGS_FRAME:
        raise ValueError(
            f"Ray address {address!r} answers, but not as a Ray server (no gRPC reply within "
            f"{timeout:g} s); give the address of a Ray head (its GCS port, or ray:// and its "
            "client port)"
        )


def _read_exactly(connection: socket.socket, size: int) -> bytes:
    data = b""
    while len(data) < size:
        chunk = connection.recv(size - len(data))
        if not chunk:
            break
        data += chunk
    return data


def _import_ray(local: bool) -> ModuleType:
    # Both switches are read when ray is imported.
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    if local:
        os.environ[_RAY_CLUSTER_SWITCH] = "0"
    import ray

    return ray


def start_local_ray(num_cpus: int) -> None:
    """Start a Ray of this machine only: every server on 127.0.0.1, no dashboard.

    Usage statistics are off unless `RAY_USAGE_STATS_ENABLED` says otherwise. For a dashboard,
    or a cluster of several machines, start Ray yourself and pass its address.

    :param num_cpus: the CPUs the local Ray offers to tasks
    :raises ValueError: if Ray, imported before with its cluster mode on, started elsewhere
    """
    ray = _import_ray(local=True)
    ray.init(
        num_cpus=num_cpus,
        _node_ip_address=LOOPBACK,
        include_dashboard=False,
        log_to_driver=False,
        configure_logging=False,
    )
    address = ray.get_runtime_context().gcs_address
    if address.rsplit(":", 1)[0] != LOOPBACK:
        ray.shutdown()
        raise ValueError(
            f"the local Ray started on {address}, not on {LOOPBACK}: ray was imported before "
            f"perlin-rl could set {_RAY_CLUSTER_SWITCH}=0; set it in the environment, or pass "
            "--ray-address"
        )


def connect_ray(address: str | None, num_cpus: int) -> tuple[ModuleType, bool]:
    """Join the Ray at `address`, or the one this process initialised, or start a local one.

    :param address: a Ray cluster's address; None = the Ray already initialised here, else a
        local Ray on 127.0.0.1 (`start_local_ray`)
    :param num_cpus: the CPUs of a local Ray started here
    :return: the ray module, and whether this call initialised it (its caller shuts it down)
    :raises ValueError: if nothing answers at the address as a Ray server
    """
    ray = _import_ray(local=address is None)
    if ray.is_initialized():
        return ray, False
    if address is None:
        start_local_ray(num_cpus)
        return ray, True
    check_ray_address(address)
    try:
        ray.init(
            address=address, include_dashboard=False, log_to_driver=False, configure_logging=False
        )
    except ConnectionError as error:
        raise ValueError(f"cannot connect to Ray at {address!r}: {error}") from None
    return ray, True


class RayBackend:
    """Runs each config as a Ray task with one CPU.

    With an address it joins that cluster (which must have perlin-rl installed, and a shared
    output dir for TensorBoard logs and models); without one it uses the Ray this process
    already initialised, or starts a local one with `workers` CPUs on 127.0.0.1 only.

    :param workers: tasks in flight at once; None = the cluster's CPUs
    :param run_fn: the training function (importable on the workers)
    :param out: the output dir passed to it
    :param address: the Ray cluster, None = local
    """

    interruptible = True

    def __init__(
        self, workers: int | None, run_fn: RunFn, out: Path | None, address: str | None = None
    ) -> None:
        ray, self._owns = connect_ray(address, workers or os.cpu_count() or 1)
        self._ray = ray
        self.capacity = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
        self._task = ray.remote(num_cpus=1, max_retries=0)(execute)
        self._run_fn, self._out = run_fn, out
        self._refs: dict[Any, str] = {}

    def submit(self, config: RunConfig) -> None:
        """Submit the run as a task."""
        self._refs[self._task.remote(self._run_fn, config, self._out)] = config.run_id

    def active(self) -> list[str]:
        """Return the runs whose task has not been collected."""
        return list(self._refs.values())

    def wait(self, timeout: float) -> list[Outcome]:
        """Collect the tasks that finished."""
        if not self._refs:
            return []
        ready, rest = self._ray.wait(list(self._refs), num_returns=1, timeout=timeout)
        if ready and rest:
            ready += self._ray.wait(rest, num_returns=len(rest), timeout=0)[0]
        outcomes = []
        for ref in ready:
            run_id = self._refs.pop(ref)
            try:
                outcomes.append(self._ray.get(ref))
            except self._ray.exceptions.RayError as error:
                outcomes.append(Outcome(run_id, None, f"Ray task failed: {error}", None))
        return outcomes

    def cancel(self) -> list[str]:
        """Cancel every task in flight."""
        ids = list(self._refs.values())
        for ref in self._refs:
            self._ray.cancel(ref, force=True)
        self._refs.clear()
        return ids

    def close(self) -> None:
        """Cancel what still runs; shut Ray down if this backend started it."""
        self.cancel()
        if self._owns:
            self._ray.shutdown()
