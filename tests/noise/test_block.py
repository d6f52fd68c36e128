"""Block serving: block boundaries, resets at the edge of a block, state across blocks."""

import numpy as np

from perlin_rl.noise import make_noise, perlin
from perlin_rl.noise.lines import line_points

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
