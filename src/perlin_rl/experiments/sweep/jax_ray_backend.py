"""The jax engine on a Ray cluster: each compiled call of lanes is a Ray task on one whole node.

Locally the engine trains every call in one process; across machines each call (one env, one
program, the seeds that fill its lanes) is a task that asks for the CPUs of the cluster's
smallest node, sets XLA up with one device per CPU, compiles and trains, and returns its runs.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from typing import Any

from perlin_rl.experiments.config.run_config import RunConfig
from perlin_rl.experiments.config.sweep_config import SweepConfig
from perlin_rl.experiments.engines.jax_engine import (
    HOST_DEVICES_FLAG,
    Message,
    program_groups,
    train_programs,
)
from perlin_rl.experiments.sweep.execution import Outcome
from perlin_rl.experiments.sweep.jax_backend import ProgramsFn
from perlin_rl.experiments.sweep.ray_backend import connect_ray


def ray_calls(runs: Sequence[RunConfig], max_lanes: int) -> list[list[RunConfig]]:
    """Split runs into the engine's calls: per env and program, the seeds that fill the lanes.

    The seeds of a call are the local engine's (`lane_width`): every noise of a seed in the
    seed's call where they fit, so a run's numbers do not depend on where it trained.

    :param runs: the runs to train
    :param max_lanes: the most lanes per call
    :return: the calls' runs, in the local engine's order
    """
    from perlin_rl.jax.ppo.trainer import lane_width

    calls = []
    for env in dict.fromkeys(run.env for run in runs):
        for group in program_groups([run for run in runs if run.env == env]):
            n_noises = len({run.noise.name for run in group})
            seeds = sorted({run.seed for run in group})
            # Where a seed's noises exceed a call, the task holds one seed and the trainer
            # splits it into calls as the local engine does.
            width = lane_width(n_noises, n_noises * len(seeds), max_lanes)
            per_call = max(1, width // n_noises)
            for start in range(0, len(seeds), per_call):
                chunk = set(seeds[start : start + per_call])
                calls.append([run for run in group if run.seed in chunk])
    return calls


def train_call(
    programs: ProgramsFn, config: SweepConfig, runs: list[RunConfig], devices: int
) -> list[Message]:
    """Train one call's runs in a fresh Ray worker with `devices` XLA CPU devices (the task).

    :param programs: the function that trains the runs (`train_programs`)
    :param config: the sweep
    :param runs: the call's runs
    :param devices: XLA's CPU devices, one per CPU of the task
    :return: the messages the engine sent: its lines, and each run's records
    """
    # The worker is fresh (max_calls=1), so jax reads these flags when the programs import it.
    flags = os.environ.get("XLA_FLAGS", "")
    os.environ["XLA_FLAGS"] = f"{flags} {HOST_DEVICES_FLAG}={devices}".strip()
    messages: list[Message] = []
    programs(config, runs, messages.append)
    return messages


def node_cpus(ray: Any) -> int:
    """Return the CPUs of the cluster's smallest live node: what a task of the engine asks for.

    :param ray: the initialised ray module
    :raises ValueError: if the cluster has no live node with CPUs
    """
    cpus = [node["Resources"].get("CPU", 0) for node in ray.nodes() if node["Alive"]]
    cpus = [int(n) for n in cpus if n >= 1]
    if not cpus:
        raise ValueError("the Ray cluster has no live node with CPUs for the jax engine")
    return min(cpus)


class JaxRayBackend:
    """Trains each call of the jax engine as a Ray task; a task's runs return when it ends.

    :param config: the sweep
    :param address: the Ray cluster (every node has perlin-rl[jax-trainer] installed)
    :param max_lanes: the most lanes per call (the trainer's MAX_LANES)
    :param programs: the function a task trains its runs with (a module-level one)
    """

    capacity = sys.maxsize
    interruptible = True

    def __init__(
        self,
        config: SweepConfig,
        address: str,
        max_lanes: int,
        programs: ProgramsFn = train_programs,
    ) -> None:
        self._config, self._max_lanes, self._programs = config, max_lanes, programs
        self._ray, self._owns = connect_ray(address, num_cpus=1)
        self.devices = node_cpus(self._ray)
        self._task = self._ray.remote(num_cpus=self.devices, max_retries=0, max_calls=1)(train_call)
        self._queued: dict[str, RunConfig] = {}
        self._refs: dict[Any, list[str]] = {}

    def submit(self, config: RunConfig) -> None:
        """Queue a run; the calls are submitted as tasks at the next `wait`."""
        self._queued[config.run_id] = config

    def active(self) -> list[str]:
        """Return the runs not yet returned."""
        return [*self._queued, *(run_id for ids in self._refs.values() for run_id in ids)]

    def _submit_calls(self) -> None:
        for call in ray_calls(list(self._queued.values()), self._max_lanes):
            ref = self._task.remote(self._programs, self._config, call, self.devices)
            self._refs[ref] = [run.run_id for run in call]
        self._queued.clear()

    def wait(self, timeout: float) -> list[Outcome]:
        """Return the runs of the tasks that ended; a failed task fails its runs."""
        if self._queued:
            self._submit_calls()
        if not self._refs:
            return []
        ready, _ = self._ray.wait(list(self._refs), num_returns=len(self._refs), timeout=timeout)
        outcomes: list[Outcome] = []
        for ref in ready:
            run_ids = self._refs.pop(ref)
            try:
                messages = self._ray.get(ref)
            except self._ray.exceptions.RayError as error:
                reason = f"Ray task of the jax engine failed: {error}"
                outcomes += [Outcome(run_id, None, reason, None) for run_id in run_ids]
                continue
            returned = set()
            for message in messages:
                if message[0] == "say":
                    print(message[1], file=sys.stderr, flush=True)
                elif message[0] == "done":
                    _, run_id, records, seconds = message
                    returned.add(run_id)
                    outcomes.append(Outcome(run_id, records, None, seconds))
            reason = "the jax engine's Ray task ended without this run"
            outcomes += [Outcome(i, None, reason, None) for i in run_ids if i not in returned]
        return outcomes

    def cancel(self) -> list[str]:
        """Cancel every task in flight and drop the queued runs."""
        ids = self.active()
        for ref in self._refs:
            self._ray.cancel(ref, force=True)
        self._refs.clear()
        self._queued.clear()
        return ids

    def close(self) -> None:
        """Cancel what still runs; disconnect from Ray if this backend connected."""
        self.cancel()
        if self._owns:
            self._ray.shutdown()
