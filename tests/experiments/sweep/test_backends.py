import ipaddress
import os
import socket
import time
from contextlib import suppress
from pathlib import Path

import pytest
import sweep_fakes

from perlin_rl.experiments.config.parsing import validate
from perlin_rl.experiments.config.sweep_config import SweepConfig
from perlin_rl.experiments.store.results_store import ResultsStore
from perlin_rl.experiments.sweep.driver import drive
from perlin_rl.experiments.sweep.jax_backend import JaxBackend
from perlin_rl.experiments.sweep.planning import plan
from perlin_rl.experiments.sweep.ray_backend import LOOPBACK, check_ray_address
from perlin_rl.experiments.sweep.runner import run_sweep

# A tiny real sweep: 2 noises x 2 seeds, 2048 steps of PPO with short rollouts.
TINY = {
    "envs": ["MountainCarContinuous-v0"],
    "noises": ["perlin", "white"],
    "seeds": 2,
    "timesteps": 2048,
    "eval_every": 1024,
    "eval_episodes": 1,
    "algo_kwargs": {"n_steps": 128, "batch_size": 64},
}


def records_by_run(out) -> dict[str, list[tuple]]:
    with ResultsStore.in_dir(out) as store:
        assert store.counts()["complete"] == len(store.runs())
        result: dict[str, list[tuple]] = {}
        for row in store.records():
            result.setdefault(row.pop("run_id"), []).append(tuple(row.values()))
    return result


def test_a_ray_address_that_does_not_answer_fails_fast():
    start = time.monotonic()
    with pytest.raises(ValueError, match="does not answer"):
        check_ray_address("ray://127.0.0.1:1", timeout=2.0)
    assert time.monotonic() - start < 3.0


def test_a_port_that_answers_but_is_not_ray_is_refused_quickly():
    # Issue 28 item 14: a plain TCP listener (the kernel accepts for it) that never speaks.
    with socket.create_server(("127.0.0.1", 0)) as listener:
        address = f"127.0.0.1:{listener.getsockname()[1]}"
        start = time.monotonic()
        with pytest.raises(ValueError, match=f"'{address}' answers, but not as a Ray server"):
            check_ray_address(address, timeout=1.0)
        assert time.monotonic() - start < 2.0


@pytest.mark.slow
def test_the_address_of_a_ray_head_passes_the_check(local_ray):
    check_ray_address(local_ray.get_runtime_context().gcs_address, timeout=5.0)


def test_the_jax_backend_keeps_what_its_process_sent_and_fails_the_rest(tmp_path, capfd):
    config = validate(SweepConfig, {**TINY, "seeds": 1})
    with ResultsStore.in_dir(tmp_path) as store:
        todo = plan(store, config)
        backend = JaxBackend(config, programs=sweep_fakes.one_then_raising_programs)
        summary = drive(store, todo, backend, len(todo))
        assert [r["status"] for r in store.runs()] == ["complete", "failed"]
        assert len(store.records(todo[0].run_id)) == len(sweep_fakes.EVALS) + 1
    assert summary.failures == {todo[1].run_id: "RuntimeError: the program diverged on purpose"}
    assert "fake engine: first call done" in capfd.readouterr().err


def test_runs_the_dead_jax_engine_never_started_stay_pending(tmp_path):
    config = validate(SweepConfig, {**TINY, "seeds": 3})
    with ResultsStore.in_dir(tmp_path) as store:
        todo = plan(store, config)
        backend = JaxBackend(config, programs=sweep_fakes.dying_in_the_second_call_programs)
        summary = drive(store, todo, backend, len(todo))
        status = {r["run_id"]: r["status"] for r in store.runs()}
        assert [status[run.run_id] for run in todo] == ["complete"] * 2 + ["failed"] * 2 + [
            "pending"
        ] * 2
        # A resumed sweep trains the never-started runs without --retry-failed.
        assert [run.run_id for run in plan(store, config)] == [run.run_id for run in todo[4:]]
    assert (summary.complete, summary.failed, summary.pending) == (2, 2, 2)
    assert set(summary.failures.values()) == {
        "the jax engine's process ended (exit code 6) during this run"
    }


@pytest.mark.slow
def test_local_and_ray_backends_give_the_same_complete_store(tmp_path, local_ray):
    # Pendulum's evaluation episodes are 200 steps (MountainCar's 999): two rollouts per run.
    config = validate(
        SweepConfig, {**TINY, "envs": ["Pendulum-v1"], "timesteps": 1024, "eval_every": 512}
    )
    local = run_sweep(config, tmp_path / "local", backend="local", workers=2)
    remote = run_sweep(config, tmp_path / "ray", backend="ray", workers=2)
    assert (local.complete, remote.complete) == (4, 4)
    on_local, on_ray = records_by_run(tmp_path / "local"), records_by_run(tmp_path / "ray")
    assert on_local == on_ray
    # Each run: evaluations at 0, 512 and 1024, and a train record per rollout of 512 steps.
    for rows in on_local.values():
        kinds = [(row[1], row[0]) for row in rows]
        assert sorted(kinds) == sorted(
            [("eval", 0), ("eval", 512), ("eval", 1024), ("train", 512), ("train", 1024)]
        )
    assert len({tuple(rows) for rows in on_local.values()}) == 4  # seeds and noises differ
    assert (tmp_path / "ray" / "tb").is_dir()


@pytest.mark.slow
def test_a_failing_run_on_ray_is_recorded(tmp_path, local_ray):
    # Ray's workers do not have the tests on their path: ship the fake by value.
    local_ray.cloudpickle.register_pickle_by_value(sweep_fakes)
    config = validate(SweepConfig, {**TINY, "timesteps": 1})
    summary = run_sweep(config, tmp_path, backend="ray", workers=2, run_fn=sweep_fakes.failing_run)
    assert (summary.complete, summary.failed) == (3, 1)


def _descendants(pid: int) -> list[int]:
    children = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        children += [int(c) for c in (task / "children").read_text().split()]
    return [p for child in children for p in (child, *_descendants(child))]


def _listening_addresses(pids: list[int]) -> dict[str, set[str]]:
    # Process name -> the IPs of the TCP sockets it listens on, from /proc (no extra package).
    inodes: dict[str, str] = {}
    for pid in pids:
        with suppress(OSError):
            name = Path(f"/proc/{pid}/comm").read_text().strip()
            for fd in Path(f"/proc/{pid}/fd").iterdir():
                with suppress(OSError):
                    target = os.readlink(fd)
                    if target.startswith("socket:["):
                        inodes[target[8:-1]] = name
    found: dict[str, set[str]] = {}
    for table in ("tcp", "tcp6"):
        for line in Path(f"/proc/net/{table}").read_text().splitlines()[1:]:
            fields = line.split()
            local, state, inode = fields[1], fields[3], fields[9]
            if state != "0A" or inode not in inodes:  # 0A: LISTEN
                continue
            raw = bytes.fromhex(local.split(":")[0])
            # The kernel prints each 32-bit word of the address in host (little-endian) order.
            packed = b"".join(raw[i : i + 4][::-1] for i in range(0, len(raw), 4))
            ip = ipaddress.ip_address(packed)
            if isinstance(ip, ipaddress.IPv6Address) and ip.ipv4_mapped is not None:
                ip = ip.ipv4_mapped
            found.setdefault(inodes[inode], set()).add(str(ip))
    return found


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="reads Linux's /proc")
def test_the_local_ray_listens_on_loopback_only(local_ray):
    assert local_ray.get_runtime_context().gcs_address.startswith(f"{LOOPBACK}:")
    assert [node["NodeManagerAddress"] for node in local_ray.nodes()] == [LOOPBACK]
    # Every TCP port that Ray's processes (GCS, raylet, agents, workers) listen on.
    listening = _listening_addresses(_descendants(os.getpid()))
    assert {"gcs_server", "raylet"} <= set(listening)
    assert set().union(*listening.values()) == {LOOPBACK}
