"""Correlation time and spectrum of the Perlin process per k_speed: docs/noise.md's k_speed table.

Measures, on the process itself (paper field, poly normaliser, one dimension per env), the lag
at which the autocorrelation first falls below 1/e and the frequency below which half the power
lies, and the line's correlation length behind `perlin_rl.noise.k_speed_for`. Statistics, not
timing. Run: `nice .venv/bin/python bench/kspeed_table.py` (about a minute).
"""

from __future__ import annotations

import math

import numpy as np

from perlin_rl.noise import k_speed_for, make_noise
from perlin_rl.noise.schedules import CORRELATION_LENGTH

SPEEDS = (0.02, 0.05, 0.1, 0.2, 0.33, 0.5, 0.9)
STREAMS = 128
SEGMENT = 4096
SEGMENTS = 8
MAX_LAG = 400
# A slow irrational speed resolves the line's autocorrelation finely in distance.
FINE_SPEED = 0.01 * (math.sqrt(5.0) - 1.0) / 2.0
FINE_SEEDS = 4


def draw(k_speed: float, steps: int, seed: int = 0, normalize: str = "poly") -> np.ndarray:
    """Return `steps` steps of `STREAMS` independent streams, float64 (steps, STREAMS).

    :param k_speed: the speed
    :param steps: the number of steps
    :param seed: the process's seed
    :param normalize: the normaliser
    """
    proc = make_noise(
        "perlin", (STREAMS, 1), seed=seed, k_speed=k_speed, normalize=normalize, restart="never"
    )
    return np.stack([proc.sample()[:, 0] for _ in range(steps)]).astype(np.float64)


def autocorrelation(x: np.ndarray, max_lag: int) -> np.ndarray:
    """Return the autocorrelation at lags 0..max_lag, pooled over streams (mean 0 known).

    :param x: (steps, streams)
    :param max_lag: the largest lag
    """
    n = x.shape[0]
    spectrum = np.fft.rfft(x, n=2 * n, axis=0)
    acov = np.fft.irfft(np.abs(spectrum) ** 2, axis=0)[: max_lag + 1].sum(axis=1)
    acov /= (n - np.arange(max_lag + 1)) * x.shape[1]
    return acov / acov[0]


def first_below(rho: np.ndarray, level: float) -> tuple[int, float]:
    """Return the first lag with rho below `level` and the crossing interpolated linearly.

    :param rho: autocorrelation at lags 0, 1, ...
    :param level: the level
    """
    lag = int(np.argmax(rho < level))
    before, after = rho[lag - 1], rho[lag]
    return lag, lag - 1 + (before - level) / (before - after)


def half_power_frequency(x: np.ndarray) -> float:
    """Return the frequency (cycles per step) below which half the power lies (Welch, Hann).

    :param x: (SEGMENT * SEGMENTS, streams)
    """
    window = np.hanning(SEGMENT)[:, None]
    power = np.zeros(SEGMENT // 2 + 1)
    for start in range(0, x.shape[0] - SEGMENT + 1, SEGMENT):
        power += (np.abs(np.fft.rfft(x[start : start + SEGMENT] * window, axis=0)) ** 2).sum(1)
    cumulative = np.cumsum(power) / power.sum()
    freqs = np.fft.rfftfreq(SEGMENT)
    return float(np.interp(0.5, cumulative, freqs))


def main() -> None:
    """Print the correlation length and the per-k_speed table."""
    for normalize in ("poly", "quantile"):
        lengths = [
            first_below(
                autocorrelation(draw(FINE_SPEED, SEGMENT * SEGMENTS, seed, normalize), 200),
                1 / math.e,
            )[1]
            * FINE_SPEED
            for seed in range(1, 1 + FINE_SEEDS)
        ]
        print(
            f"correlation length ({normalize}): the line's autocorrelation falls to 1/e at "
            f"{np.mean(lengths):.4f} cells (sd over {FINE_SEEDS} seeds of {STREAMS} streams "
            f"{np.std(lengths, ddof=1):.4f}; shipped CORRELATION_LENGTH = {CORRELATION_LENGTH})"
        )
    print(
        "| k_speed | steps per cell | lag-1 autocorr | first lag below 1/e "
        "| correlation time (steps) | half-power frequency (cycles/step) | its period (steps) "
        "| `k_speed_for(correlation time)` |"
    )
    print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for k_speed in SPEEDS:
        x = draw(k_speed, SEGMENT * SEGMENTS)
        rho = autocorrelation(x, MAX_LAG)
        lag, crossing = first_below(rho, 1 / math.e)
        half = half_power_frequency(x)
        print(
            f"| {k_speed:g} | {1 / k_speed:.1f} | {rho[1]:.3f} | {lag} | {crossing:.2f} "
            f"| {half:.4f} | {1 / half:.1f} | {k_speed_for(max(crossing, 0.51)):.3f} |"
        )


if __name__ == "__main__":
    main()
