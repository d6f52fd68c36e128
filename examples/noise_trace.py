"""The noise alone: draw Perlin and white noise, compare their smoothness, plot their traces.

Run: python examples/noise_trace.py [--steps 500] [--out noise_trace.png]
"""

from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")  # write a file, need no display
import matplotlib.pyplot as plt
import numpy as np

from perlin_rl.metrics import mean_squared_jerk
from perlin_rl.noise import make_noise


def trace(kind: str, steps: int, **params: float) -> np.ndarray:
    """Return `steps` samples of one env and one action dimension of a noise kind."""
    proc = make_noise(kind, shape=(1, 1), seed=0, **params)  # 1 env, 1 action dimension
    return np.stack([proc.sample()[0, 0] for _ in range(steps)])


def steps_arg(text: str) -> int:
    """Parse --steps: a whole number >= 2 (the jerk of a trace needs two steps)."""
    try:
        steps = int(text)
    except ValueError:
        steps = 0
    if steps < 2:
        raise argparse.ArgumentTypeError(f"expected a whole number of steps >= 2, got {text!r}")
    return steps


def main() -> None:
    """Draw both noises, print their statistics and write the plot."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=steps_arg, default=500, help="steps drawn (>= 2)")
    parser.add_argument("--out", default="noise_trace.png")
    args = parser.parse_args()

    traces = {
        "perlin (k_speed=0.33)": trace("perlin", args.steps, k_speed=0.33),
        "white": trace("white", args.steps),
    }
    figure, axis = plt.subplots(figsize=(9, 3))
    for label, x in traces.items():
        lag1 = np.corrcoef(x[:-1], x[1:])[0, 1]
        msj = mean_squared_jerk(x)
        stats = f"mean {x.mean():+.2f}, std {x.std():.2f}, lag-1 corr {lag1:.2f}"
        print(f"{label}: {stats}, msj {msj:.3f}")
        axis.plot(x, label=label, linewidth=1)
    axis.set_xlabel("step")
    axis.set_ylabel("eps")
    axis.legend(loc="upper right")
    figure.tight_layout()
    figure.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
