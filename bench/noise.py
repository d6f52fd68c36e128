"""Benchmark of noise sampling: per-call latency and bulk throughput of every noise kind.

Side by side in one process, for shapes (1, 1), (4, 6) and (64, 17): numpy's
`Generator.standard_normal`, every `make_noise` kind, and the published code's approach (one
call of the pure-Python `perlin-noise` package per value). Run: `.venv/bin/python bench/noise.py`.
"""

from __future__ import annotations

import math
import platform
import subprocess
import time
from collections.abc import Callable

import numpy as np
from perlin_noise import PerlinNoise

from perlin_rl.noise import NOISE_KINDS, make_noise
from perlin_rl.noise.lines import line_fraction, line_values

SHAPES = ((1, 1), (4, 6), (64, 17))
# Each row is timed for about this long in total, over many refills of the Perlin block.
TARGET_SECONDS = 0.5
REPEATS = 5


def calibrate(call: Callable[[], object], target: float) -> int:
    """Return the number of calls that take about `target` seconds."""
    call()
    start = time.perf_counter()
    n = 0
    while time.perf_counter() - start < target / 10:
        call()
        n += 1
    return max(1, n * 10)


def time_loop(call: Callable[[], object], loops: int) -> float:
    """Return the mean time of one call over `loops` calls."""
    start = time.perf_counter()
    for _ in range(loops):
        call()
    return (time.perf_counter() - start) / loops


def seconds_per_call(call: Callable[[], object], target: float = TARGET_SECONDS) -> float:
    """Return the best-of-REPEATS mean time of one call, over loops of about `target` s."""
    loops = calibrate(call, target)
    return min(time_loop(call, loops) for _ in range(REPEATS))


def interleaved(calls: dict[str, Callable[[], object]]) -> dict[str, float]:
    """Time every call in rounds and keep each one's best round.

    Interleaving makes load from other processes hit all calls alike.
    """
    loops = {name: calibrate(call, TARGET_SECONDS / REPEATS) for name, call in calls.items()}
    best = dict.fromkeys(calls, math.inf)
    for _ in range(REPEATS):
        for name, call in calls.items():
            best[name] = min(best[name], time_loop(call, loops[name]))
    return best


def published_sampler(shape: tuple[int, ...]) -> Callable[[], np.ndarray]:
    """One step of the published code's Perlin noise: a perlin-noise call per value."""
    noise = PerlinNoise(octaves=1, seed=0)
    n_values = math.prod(shape)
    state = {"t": 0}

    def step() -> np.ndarray:
        state["t"] += 1
        x = state["t"] * 0.33
        return np.array([noise([x, math.pi + 2 * a]) for a in range(n_values)]).reshape(shape)

    return step


def cpu_model() -> str:
    """Return the CPU model name from lscpu."""
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return platform.processor() or "unknown"
    for line in out.splitlines():
        if line.startswith("Model name:"):
            return line.split(":", 1)[1].strip()
    return "unknown"


def engine_throughput(n_steps: int) -> float:
    """Return the values/s of the block engine alone for 64 envs x 17 dims x `n_steps`."""
    seeds = np.arange(64, dtype=np.uint64)
    start = np.zeros(64, dtype=np.int64)
    frac = line_fraction(math.pi)
    seconds = seconds_per_call(lambda: line_values(seeds, start, n_steps, 0.33, frac, 17), 1.0)
    return 64 * 17 * n_steps / seconds


def standard_normal_sampler(shape: tuple[int, ...]) -> Callable[[], np.ndarray]:
    """One call of numpy's standard_normal of `shape`, the white-noise baseline."""
    rng = np.random.default_rng(0)
    return lambda: rng.standard_normal(shape)


def main() -> None:
    """Print the benchmark table as markdown."""
    print(
        f"machine: {cpu_model()}, {platform.python_implementation()} {platform.python_version()}, "
        f"numpy {np.__version__}"
    )
    print()
    print("| noise | shape | us / call | x standard_normal | M values / s |")
    print("| --- | --- | ---: | ---: | ---: |")
    for shape in SHAPES:
        n_values = math.prod(shape)
        calls: dict[str, Callable[[], object]] = {
            "numpy standard_normal": standard_normal_sampler(shape)
        }
        for kind in NOISE_KINDS:
            calls[kind] = make_noise(kind, shape, seed=0).sample
        calls["perlin (quantile)"] = make_noise(
            "perlin", shape, seed=0, normalize="quantile"
        ).sample
        calls["published: perlin-noise per value"] = published_sampler(shape)
        rows = list(interleaved(calls).items())
        baseline = rows[0][1]
        for name, seconds in rows:
            print(
                f"| {name} | {shape} | {seconds * 1e6:.2f} | {seconds / baseline:.2f} "
                f"| {n_values / seconds / 1e6:.3f} |"
            )
    print()
    for n_steps in (make_noise("perlin", (64, 17)).block_steps, 1024):
        print(
            f"block engine alone, 64 envs x 17 dims x {n_steps} steps: "
            f"{engine_throughput(n_steps) / 1e6:.1f} M values/s"
        )


if __name__ == "__main__":
    main()
