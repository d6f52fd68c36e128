"""Block serving: block boundaries, resets at the edge of a block, state across blocks."""

import tracemalloc

import numpy as np
import pytest

from perlin_rl.noise import make_noise, perlin
from perlin_rl.noise.fields import FIELDS
from perlin_rl.noise.lines import line_points, line_values

from .helpers import run


def test_block_holds_about_65536_values_within_8_to_4096_steps():
    sizes = {
        shape: make_noise("perlin", shape).block_steps for shape in [(1, 1), (64, 17), (4096, 64)]
    }
    assert sizes == {(1, 1): 4096, (64, 17): 60, (4096, 64): 8}


def test_stream_is_seamless_across_blocks_and_resets_at_block_edges():
    proc = make_noise("perlin", (2, 1), seed=0, k_speed=0.1)
    block = proc.block_steps
    run(proc, block)
    proc.reset([1])
    x = run(proc, block + 10)
    seeds = proc.state_dict()["episode_seeds"][:, 0]
    c = proc._normalizer.coefficients[0]
    frac = np.pi - 3
    expected_0 = c * perlin(
        line_points(np.arange(block, 2 * block + 10), 0.1, frac, 1), int(seeds[0])
    )
    expected_1 = c * perlin(line_points(np.arange(block + 10), 0.1, frac, 1), int(seeds[1]))
    assert np.max(np.abs(x[:, 0] - expected_0)) < 1e-4
    assert np.max(np.abs(x[:, 1] - expected_1)) < 1e-4
    assert np.array_equal(proc.state_dict()["steps"], [2 * block + 10, block + 10])


# Step 999 of make_noise("perlin", (2, 3), seed=7, k_speed=k), as the engine gave it before
# it learnt to skip the columns between steps: the values must not move.
STEP_999 = {
    0.33: [
        *(-0.35300013422966003, -1.5722320079803467, 0.8162010908126831),
        *(-1.1092028617858887, 0.39191189408302307, 0.8402621150016785),
    ],
    2.5: [
        *(-0.31090736389160156, -0.34040015935897827, 0.04847094789147377),
        *(-0.6115509271621704, -0.1208568662405014, 0.13951370120048523),
    ],
    33.3: [
        *(-0.24884016811847687, -0.11169078946113586, 1.3236937522888184),
        *(0.928065836429596, 0.44064033031463623, -1.528663992881775),
    ],
}


@pytest.mark.parametrize("k_speed", list(STEP_999))
def test_values_are_bit_identical_to_the_engine_that_hashed_every_column(k_speed):
    proc = make_noise("perlin", (2, 3), seed=7, k_speed=k_speed)
    step = [proc.sample().copy() for _ in range(1000)][999]
    assert np.array_equal(step.ravel(), np.array(STEP_999[k_speed], dtype=np.float32))


@pytest.mark.parametrize("field", FIELDS)
@pytest.mark.parametrize("k_speed", [2.5, 7.3, 3333.3])
def test_a_block_that_skips_columns_equals_its_steps_one_at_a_time(k_speed, field):
    seeds = np.array([3, 2**63 + 1, 99], dtype=np.uint64)
    start = np.array([0, 17, 4000], dtype=np.int64)
    block = line_values(seeds, start, 200, k_speed, 0.14, 4, field)
    # One step spans at most two columns, so each single step hashes its cell's columns.
    single = [line_values(seeds, start + i, 1, k_speed, 0.14, 4, field)[0] for i in range(200)]
    assert np.array_equal(block, np.stack(single))


@pytest.mark.parametrize("k_speed", [333.3, 3333.3, 1e6 + 0.5])
def test_memory_per_block_does_not_grow_with_k_speed(k_speed):
    def peak_bytes(speed: float) -> int:
        proc = make_noise("perlin", (4, 6), seed=0, k_speed=speed)
        tracemalloc.start()
        try:
            for _ in range(proc.block_steps + 1):  # the first block and a refill
                proc.sample()
            return tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()

    # A block of 2730 steps x 24 values: a few MiB whatever the speed (the engine that hashed
    # every column between the first and the last step took 3.25 GiB at k_speed 3333.3).
    assert peak_bytes(k_speed) < 1.5 * peak_bytes(0.33) + 2**20
