"""Run functions for sweep tests: real seams of `run_sweep(run_fn=...)`, no training.

Module-level so that spawned workers import them by name; records follow the config only.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from dataclasses import astuple
from pathlib import Path

from perlin_rl.experiments.config.run_config import RunConfig
from perlin_rl.experiments.config.sweep_config import SweepConfig
from perlin_rl.experiments.engines.jax_engine import HOST_DEVICES_FLAG
from perlin_rl.experiments.store.results_store import EvalRecord, ResultsStore

EVALS = (0, 50, 100)


def expected_records(config: RunConfig) -> list[EvalRecord]:
    base = float(config.seed + 10 * len(config.noise.name))
    records = [
        EvalRecord(t, "eval", base + t, 0.5, base, None, 0.1 * config.seed, 2) for t in EVALS
    ]
    records.append(EvalRecord(100, "train", base, 1.0, None, None, 0.2, 3))
    return records


def records_by_run(store: ResultsStore) -> dict[str, list[tuple]]:
    # A store's evaluations per run, as the tuples of their records (in the store's order).
    by_run: dict[str, list[tuple]] = {}
    for row in store.records():
        record = EvalRecord(**{k: v for k, v in row.items() if k != "run_id"})
        by_run.setdefault(row["run_id"], []).append(astuple(record))
    return by_run


def fake_run(config: RunConfig, out: Path | None) -> list[EvalRecord]:
    return expected_records(config)


def failing_run(config: RunConfig, out: Path | None) -> list[EvalRecord]:
    if config.seed == 1 and config.noise.name == "white":
        raise RuntimeError("diverged on purpose")
    return expected_records(config)


def dying_run(config: RunConfig, out: Path | None) -> list[EvalRecord]:
    if config.seed == 0 and config.noise.name == "perlin":
        os._exit(9)
    return expected_records(config)


def slow_run(config: RunConfig, out: Path | None) -> list[EvalRecord]:
    # A file per run that started, for tests that signal a sweep whose runs are under way.
    markers = os.environ.get("FAKE_RUN_MARKERS")
    if markers:
        (Path(markers) / config.run_id.replace("/", "_")).touch()
    time.sleep(float(os.environ.get("FAKE_RUN_SECONDS", "0.5")))
    return expected_records(config)


def one_then_raising_programs(
    config: SweepConfig, runs: Sequence[RunConfig], send: Callable[[tuple], None]
) -> None:
    # A jax engine's programs (`JaxBackend(programs=...)`): one call's run, then an error.
    send(("start", [runs[0].run_id]))
    send(("say", "fake engine: first call done"))
    send(("done", runs[0].run_id, expected_records(runs[0]), 1.0))
    send(("start", [runs[1].run_id]))
    raise RuntimeError("the program diverged on purpose")


def dying_in_the_second_call_programs(
    config: SweepConfig, runs: Sequence[RunConfig], send: Callable[[tuple], None]
) -> None:
    # A jax engine's programs whose process dies (as XLA's abort) in its second call of two
    # runs: the first call's two runs are done, the later calls' runs never started.
    send(("start", [run.run_id for run in runs[:2]]))
    for run in runs[:2]:
        send(("done", run.run_id, expected_records(run), 1.0))
    send(("start", [run.run_id for run in runs[2:4]]))
    os._exit(6)


def devices_checking_programs(
    config: SweepConfig, runs: Sequence[RunConfig], send: Callable[[tuple], None]
) -> None:
    # A jax engine's programs that return every run if XLA was set up with 2 CPU devices.
    if "--xla_force_host_platform_device_count=2" not in os.environ.get("XLA_FLAGS", ""):
        raise RuntimeError(f"XLA_FLAGS without 2 devices: {os.environ.get('XLA_FLAGS')!r}")
    send(("say", f"fake engine: {len(runs)} runs"))
    for run in runs:
        send(("done", run.run_id, expected_records(run), 1.0))


def node_reporting_programs(
    config: SweepConfig, runs: Sequence[RunConfig], send: Callable[[tuple], None]
) -> None:
    # A jax engine's programs that say which Ray node trained them, with how many XLA devices.
    import ray

    flags = os.environ.get("XLA_FLAGS", "")
    devices = flags.rsplit(f"{HOST_DEVICES_FLAG}=", 1)[-1].split()[0]
    time.sleep(float(os.environ.get("FAKE_RUN_SECONDS", "0")))  # tasks overlap: both nodes busy
    node = ray.get_runtime_context().get_node_id()
    send(("say", f"fake engine on node {node} with {devices} XLA devices: {len(runs)} runs"))
    for run in runs:
        send(("done", run.run_id, expected_records(run), 1.0))
