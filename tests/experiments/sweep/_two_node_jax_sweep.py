"""A jax-engine sweep on a two-node Ray cluster of this machine: python _two_node_jax_sweep.py OUT.

Run in a process of its own by the two-node test, since the test session's Ray is initialised
already. Both nodes (2 CPUs and 1 CPU) listen on 127.0.0.1 only; the fake programs say where
they ran on stderr, and the last stdout line is the sweep's summary as JSON.
"""

import json
import os
import sys
from dataclasses import astuple

# Before Ray is imported: its servers, the GCS included, then bind to 127.0.0.1 only.
os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"

import ray
import sweep_fakes
from ray.cluster_utils import Cluster

from perlin_rl.experiments.config.parsing import validate
from perlin_rl.experiments.config.sweep_config import SweepConfig
from perlin_rl.experiments.store.results_store import ResultsStore
from perlin_rl.experiments.sweep.driver import drive
from perlin_rl.experiments.sweep.jax_ray_backend import JaxRayBackend
from perlin_rl.experiments.sweep.planning import plan
from perlin_rl.experiments.sweep.ray_backend import LOOPBACK

CONFIG = {"envs": ["MountainCarContinuous-v0"], "noises": ["perlin", "white"], "seeds": 3}
NODE = {"node_ip_address": LOOPBACK, "include_dashboard": False}


def main(out: str) -> None:
    """Start the cluster, train the sweep's three calls on it, print the summary, stop it."""
    cluster = Cluster(
        initialize_head=True, head_node_args={"num_cpus": 2, **NODE}, enable_token_auth=False
    )
    try:
        cluster.add_node(num_cpus=1, **NODE)
        cluster.wait_for_nodes()
        config = validate(SweepConfig, CONFIG)
        with ResultsStore.in_dir(out) as store:
            todo = plan(store, config)
            backend = JaxRayBackend(
                config,
                cluster.address,
                max_lanes=2,
                programs=sweep_fakes.node_reporting_programs,
            )
            devices = backend.devices
            summary = drive(store, todo, backend, len(todo))
            stored = sweep_fakes.records_by_run(store)
            right = all(
                sorted(stored.get(run.run_id, []))
                == sorted(astuple(r) for r in sweep_fakes.expected_records(run))
                for run in todo
            )
        print(
            json.dumps(
                {
                    "devices": devices,
                    "complete": summary.complete,
                    "failures": summary.failures,
                    "records_right": right,
                }
            )
        )
    finally:
        ray.shutdown()
        cluster.shutdown()


if __name__ == "__main__":
    main(sys.argv[1])
