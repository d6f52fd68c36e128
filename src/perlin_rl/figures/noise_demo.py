"""The noise demo: the paper's figure 5, figure 2 and a table of each noise's statistics.

Figure 5 is every noise on a static N(0, 1) policy; figure 2 is 1-D and 2-D Perlin noise.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from perlin_rl.extras import extra_needed
from perlin_rl.metrics import mean_squared_jerk
from perlin_rl.noise import make_noise, perlin
from perlin_rl.noise.lines import line_fraction

with extra_needed("perlin_rl.figures", "figures"):
    from matplotlib.figure import Figure

FIGURE5_STEPS = 100
HISTOGRAM_STEPS = 2000
# The pooled statistics use this many envs x dimensions, each a rollout of HISTOGRAM_STEPS.
STATS_SHAPE = (16, 4)
# The columns of the statistics table; docs/noise.md ("Per-kind statistics") describes each.
TABLE_COLUMNS = (
    "noise",
    "mean",
    "std",
    "rollout std",
    "mean spread",
    "std drift",
    "lag-1 autocorr",
    "MSJ",
)


@dataclass(frozen=True)
class DemoNoise:
    """One noise of the demo: its label, kind and parameters.

    :param label: the name shown in figures and tables
    :param kind: a NOISE_KINDS name
    :param params: keyword arguments of `make_noise`
    """

    label: str
    kind: str
    params: dict[str, Any]


# Colored sequences span the whole rollout, as they would span an episode.
FIGURE5_NOISES = (
    DemoNoise("White", "white", {}),
    DemoNoise("Pink", "pink", {"seq_len": HISTOGRAM_STEPS}),
    DemoNoise("Half-beta", "halfbeta", {"seq_len": HISTOGRAM_STEPS}),
    DemoNoise("Perlin", "perlin", {}),
    DemoNoise("Harmonic Perlin", "harmonic_perlin", {}),
    DemoNoise("Dirty Perlin", "dirty_perlin", {}),
)
TABLE_NOISES = (
    *FIGURE5_NOISES,
    DemoNoise("Perlin (quantile)", "perlin", {"normalize": "quantile"}),
    DemoNoise("Colored beta=2", "colored", {"beta": 2.0, "seq_len": HISTOGRAM_STEPS}),
    DemoNoise("OU", "ou", {}),
)


def rollout(noise: DemoNoise, shape: tuple[int, ...], n_steps: int, seed: int) -> np.ndarray:
    """Sample `n_steps` steps of a noise from the start of an episode.

    :param noise: the noise
    :param shape: the process shape (envs, dims)
    :param n_steps: the number of steps
    :param seed: the process seed
    :return: float64 array (n_steps, *shape)
    """
    proc = make_noise(noise.kind, shape, seed=seed, **noise.params)
    return np.stack([proc.sample() for _ in range(n_steps)]).astype(np.float64)


def noise_statistics(x: np.ndarray) -> dict[str, float]:
    """Return the pooled moments, the drift of each rollout's moments, lag-1 autocorr and MSJ.

    The drift (section 3.3, figure 5) is how far one finite rollout's empirical mean and std
    stray from the policy's N(0, 1): the spread over rollouts of the per-rollout mean, and the
    mean absolute deviation of the per-rollout std from 1.

    :param x: array (T, ...) of rollouts, time on axis 0
    :return: the statistics by name
    """
    flat = x.reshape(x.shape[0], -1)
    lag1 = np.corrcoef(flat[1:].ravel(), flat[:-1].ravel())[0, 1]
    rollout_std = flat.std(axis=0)
    return {
        "mean": float(flat.mean()),
        "std": float(flat.std()),
        "rollout_std": float(rollout_std.mean()),
        "rollout_mean_spread": float(flat.mean(axis=0).std()),
        "rollout_std_drift": float(np.abs(rollout_std - 1.0).mean()),
        "lag1_autocorr": float(lag1),
        "msj": mean_squared_jerk(flat),
    }


def write_figure5(path: Path, seed: int) -> None:
    """Draw 100-step trajectories and 2000-step histograms against the N(0, 1) density.

    :param path: the PNG to write
    :param seed: seed of every noise
    """
    fig = Figure(figsize=(3 * len(FIGURE5_NOISES), 5.5), layout="constrained")
    axes = fig.subplots(2, len(FIGURE5_NOISES), sharey="row")
    grid = np.linspace(-4, 4, 200)
    for column, noise in enumerate(FIGURE5_NOISES):
        x = rollout(noise, (1,), HISTOGRAM_STEPS, seed)[:, 0]
        top, bottom = axes[0, column], axes[1, column]
        top.plot(np.arange(FIGURE5_STEPS), x[:FIGURE5_STEPS], lw=1.2)
        top.set_title(noise.label)
        top.set_xlabel("step")
        top.set_ylim(-3.5, 3.5)
        bottom.hist(x, bins=40, range=(-4, 4), density=True, alpha=0.6)
        bottom.plot(grid, stats.norm.pdf(grid), "k-", lw=1.5, label="policy N(0, 1)")
        bottom.plot(grid, stats.norm.pdf(grid, x.mean(), x.std()), "k:", lw=1.5, label="fit")
        bottom.set_xlabel(f"mean {x.mean():+.2f}, std {x.std():.2f}")
    axes[0, 0].set_ylabel("noise")
    axes[1, 0].set_ylabel("density")
    axes[1, 0].legend(loc="upper left", fontsize="small")
    fig.savefig(path, dpi=110)


def write_figure2(path: Path, seed: int) -> None:
    """Draw 1-D Perlin noise over ten cells and 2-D Perlin noise over eight by eight cells.

    Panel (a) also shows 2-D Perlin along the line y = 8 + frac(pi), the kind of line the
    Perlin process samples; it is not forced to 0 at integer x.

    :param path: the PNG to write
    :param seed: seed of the gradient fields
    """
    fig = Figure(figsize=(10, 4), layout="constrained")
    line, image = fig.subplots(1, 2, width_ratios=(1.6, 1))
    xs = np.linspace(0, 10, 1001)
    line.plot(xs, perlin(xs[:, None], seed=seed), label="1-D Perlin (gradients +-1)")
    on_line = np.stack([xs, np.full_like(xs, 8 + line_fraction(math.pi))], axis=-1)
    line.plot(xs, perlin(on_line, seed=seed), label="2-D Perlin on a sampling line")
    line.plot(np.arange(11), np.zeros(11), "k.", label="lattice points of 1-D (value 0)")
    line.set_title("(a) 1-D Perlin noise")
    line.set_xlabel("x")
    line.legend(loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=3, fontsize="small")
    side = np.linspace(0, 8, 257)
    points = np.stack(np.meshgrid(side, side), axis=-1)
    shown = image.imshow(perlin(points, seed=seed), origin="lower", extent=(0, 8, 0, 8))
    image.set_title("(b) 2-D Perlin noise")
    fig.colorbar(shown, ax=image, shrink=0.8)
    fig.savefig(path, dpi=110)


def write_noise_table(md_path: Path, csv_path: Path, seed: int) -> list[dict[str, Any]]:
    """Measure every demo noise on 64 rollouts of 2000 steps and write markdown and CSV.

    :param md_path: the markdown table to write
    :param csv_path: the CSV table to write
    :param seed: seed of every noise
    :return: one row of statistics per noise
    """
    rows = [
        {
            "noise": noise.label,
            **noise_statistics(rollout(noise, STATS_SHAPE, HISTOGRAM_STEPS, seed)),
        }
        for noise in TABLE_NOISES
    ]
    with csv_path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    n_rollouts = int(np.prod(STATS_SHAPE))
    lines = [
        f"Empirical statistics of each noise over {n_rollouts} rollouts of {HISTOGRAM_STEPS} "
        f"steps (seed {seed}). Rollout std: the mean std within one rollout; mean spread: the "
        "std over rollouts of a rollout's mean; std drift: the mean |rollout std - 1|.",
        "",
        "| " + " | ".join(TABLE_COLUMNS) + " |",
        "| --- |" + " ---: |" * (len(TABLE_COLUMNS) - 1),
    ]
    lines += [
        f"| {r['noise']} | {r['mean']:+.3f} | {r['std']:.3f} | {r['rollout_std']:.3f} "
        f"| {r['rollout_mean_spread']:.3f} | {r['rollout_std_drift']:.3f} "
        f"| {r['lag1_autocorr']:.3f} | {r['msj']:.3f} |"
        for r in rows
    ]
    md_path.write_text("\n".join(lines) + "\n")
    return rows


def write_noise_figures(out_dir: Path, seed: int = 0) -> Path:
    """Write figure 5, figure 2 and the statistics table of the noises into `out_dir`.

    :param out_dir: the directory (created if missing)
    :param seed: seed of every noise
    :return: the path of the markdown table
    """
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ValueError(f"--out {str(out_dir)!r} exists and is not a directory")
    out_dir.mkdir(parents=True, exist_ok=True)
    write_figure5(out_dir / "figure5_noises.png", seed)
    write_figure2(out_dir / "figure2_perlin.png", seed)
    table = out_dir / "noise_stats.md"
    write_noise_table(table, out_dir / "noise_stats.csv", seed)
    return table
