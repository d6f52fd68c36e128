import pytest

from perlin_rl.experiments.sweep.ray_backend import start_local_ray


@pytest.fixture(scope="session")
def local_ray():
    """A Ray of this machine on 127.0.0.1 with 2 CPUs, shared by the tests that need one."""
    start_local_ray(num_cpus=2)
    import ray

    yield ray
    ray.shutdown()
