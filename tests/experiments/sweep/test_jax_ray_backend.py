import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import sweep_fakes

from perlin_rl.experiments.config.parsing import validate
from perlin_rl.experiments.config.sweep_config import SweepConfig
from perlin_rl.experiments.store.results_store import ResultsStore
from perlin_rl.experiments.sweep.driver import drive
from perlin_rl.experiments.sweep.jax_ray_backend import JaxRayBackend, ray_calls
from perlin_rl.experiments.sweep.planning import plan
from perlin_rl.experiments.sweep.runner import run_sweep

TINY = {
    "envs": ["MountainCarContinuous-v0"],
    "noises": ["perlin", "white"],
    "seeds": 2,
    "timesteps": 2048,
    "eval_every": 2048,
    "eval_episodes": 1,
}


def test_calls_hold_every_noise_of_their_seeds_per_env_and_program() -> None:
    config = validate(
        SweepConfig,
        {
            "envs": ["MountainCarContinuous-v0", "mazes/MazeStatic-v1"],
            "noises": ["perlin", "white", "pink", "gsde"],
            "seeds": 5,
        },
    )
    calls = ray_calls(config.runs(), max_lanes=6)
    shapes = [
        (call[0].env, sorted({r.noise.name for r in call}), sorted({r.seed for r in call}))
        for call in calls
    ]
    noises = ["perlin", "pink", "white"]
    expected = [
        (env, noise_names, seeds)
        for env in config.envs
        for noise_names, chunks in ((noises, ([0, 1], [2, 3], [4])), (["gsde"], ([0, 1, 2, 3, 4],)))
        for seeds in chunks
    ]
    assert shapes == expected
    assert sorted(r.run_id for call in calls for r in call) == sorted(
        r.run_id for r in config.runs()
    )
    # A call is every noise of each of its seeds.
    sizes = [len(noises) * len(seeds) for _, noises, seeds in shapes]
    assert [len(call) for call in calls] == sizes


@pytest.mark.slow
def test_each_call_is_a_ray_task_with_xla_set_up_for_its_cpus(tmp_path, local_ray, capfd) -> None:
    local_ray.cloudpickle.register_pickle_by_value(sweep_fakes)
    config = validate(SweepConfig, {**TINY, "seeds": 3})
    address = local_ray.get_runtime_context().gcs_address
    with ResultsStore.in_dir(tmp_path) as store:
        todo = plan(store, config)
        backend = JaxRayBackend(
            config, address, max_lanes=4, programs=sweep_fakes.devices_checking_programs
        )
        assert backend.devices == 2  # the local Ray's one node
        summary = drive(store, todo, backend, len(todo))
        assert summary.complete == 6 and not summary.failures
        for run in todo:
            assert len(store.records(run.run_id)) == len(sweep_fakes.EVALS) + 1
    # Seeds 0-1 in one task, seed 2 in another: each said its runs.
    said = capfd.readouterr().err
    assert said.count("fake engine: 4 runs") == 1 and said.count("fake engine: 2 runs") == 1


@pytest.mark.slow
def test_a_failed_task_fails_its_runs_and_keeps_the_other_tasks(tmp_path, local_ray) -> None:
    local_ray.cloudpickle.register_pickle_by_value(sweep_fakes)
    config = validate(SweepConfig, {**TINY, "seeds": 2})
    address = local_ray.get_runtime_context().gcs_address
    with ResultsStore.in_dir(tmp_path) as store:
        todo = plan(store, config)
        backend = JaxRayBackend(
            config, address, max_lanes=2, programs=sweep_fakes.one_then_raising_programs
        )
        summary = drive(store, todo, backend, len(todo))
    # Two tasks (one seed each) raise after their first run: a task's runs return together.
    assert summary.complete == 0 and len(summary.failures) == 4
    assert all("the program diverged on purpose" in why for why in summary.failures.values())


@pytest.mark.slow
def test_the_jax_engine_on_ray_writes_the_numbers_of_the_local_engine(tmp_path, local_ray) -> None:
    config = validate(SweepConfig, TINY)
    address = local_ray.get_runtime_context().gcs_address
    assert run_sweep(config, tmp_path / "local", backend="jax").complete == 4
    assert run_sweep(config, tmp_path / "ray", backend="jax", ray_address=address).complete == 4
    stored = []
    for out in ("local", "ray"):
        with ResultsStore.in_dir(tmp_path / out) as store:
            stored.append((store.records(), store.get_meta("engine")))
    assert stored[0][0] == stored[1][0] and stored[1][1] == "jax"


@pytest.mark.slow
def test_calls_run_as_tasks_on_both_nodes_of_a_two_node_cluster(tmp_path) -> None:
    # In a process of its own: this session's Ray is initialised already.
    here = Path(__file__).parent
    path = os.pathsep.join(filter(None, [str(here), os.environ.get("PYTHONPATH")]))
    env = {**os.environ, "PYTHONPATH": path, "FAKE_RUN_SECONDS": "5"}
    done = subprocess.run(
        [sys.executable, str(here / "_two_node_jax_sweep.py"), str(tmp_path)],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    summary = json.loads(done.stdout.strip().splitlines()[-1])
    # A task asks for the smallest node's CPUs (1) and sets XLA up with that many devices.
    assert summary == {"devices": 1, "complete": 6, "failures": {}, "records_right": True}
    said = re.findall(r"fake engine on node (\w+) with (\d+) XLA devices: (\d+) runs", done.stderr)
    assert len(said) == 3 and {devices for _, devices, _ in said} == {"1"}
    assert {runs for _, _, runs in said} == {"2"}
    # Three one-CPU tasks of 5 s on 2 + 1 CPUs overlap, so both nodes train.
    assert len({node for node, _, _ in said}) == 2
