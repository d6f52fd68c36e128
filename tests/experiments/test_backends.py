import os
import time

import pytest
import sweep_fakes

from perlin_rl.experiments.backends import check_ray_address
from perlin_rl.experiments.config import SweepConfig
from perlin_rl.experiments.config_parsing import validate
from perlin_rl.experiments.store import ResultsStore
from perlin_rl.experiments.sweep import run_sweep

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


@pytest.fixture(scope="session")
def local_ray():
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    import ray

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    yield ray
    ray.shutdown()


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


@pytest.mark.slow
def test_local_and_ray_backends_give_the_same_complete_store(tmp_path, local_ray):
    config = validate(SweepConfig, TINY)
    local = run_sweep(config, tmp_path / "local", backend="local", workers=2)
    remote = run_sweep(config, tmp_path / "ray", backend="ray", workers=2)
    assert (local.complete, remote.complete) == (4, 4)
    on_local, on_ray = records_by_run(tmp_path / "local"), records_by_run(tmp_path / "ray")
    assert on_local == on_ray
    # Each run: evaluations at 0, 1024 and 2048, and a train record per rollout of 512 steps.
    for rows in on_local.values():
        kinds = [(row[1], row[0]) for row in rows]
        assert sorted(kinds) == sorted(
            [("eval", 0), ("eval", 1024), ("eval", 2048)]
            + [("train", t) for t in (512, 1024, 1536, 2048)]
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
