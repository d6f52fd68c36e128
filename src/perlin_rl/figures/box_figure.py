"""Figure 1's analogue: a particle in the exploration box driven by each noise, with its coverage.

The trajectories are computed apart from the plot, so tests and reports can use the numbers alone.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from perlin_rl.envs.exploration_box import ExplorationBox
from perlin_rl.extras import extra_needed
from perlin_rl.metrics import coverage
from perlin_rl.noise import make_noise
from perlin_rl.noise.perlin_process import DEFAULT_K_SPEED

BOX_NOISES = ("white", "pink", "halfbeta", "perlin")
"""The noises of figure 1, in its panel order (halfbeta added, as in the paper's baselines)."""


def box_trajectories(
    kinds: tuple[str, ...] = BOX_NOISES,
    steps: int = 1000,
    seed: int = 0,
    k_speed: float = DEFAULT_K_SPEED,
) -> dict[str, np.ndarray]:
    """Drive the exploration box with each noise from the centre, the noise value the action.

    :param kinds: noise kinds of ``perlin_rl.noise.make_noise``, each with its default
        parameters (pink and halfbeta generate sequences of ``steps``, the episode).
    :param steps: the trajectory length.
    :param seed: the seed of every noise (the same for each kind).
    :param k_speed: Perlin's speed (the paper's 0.33 by default; smaller is smoother).
    :return: kind -> positions, an array ``(steps + 1, 2)`` starting at the centre.
    """
    if steps < 2:
        raise ValueError(f"steps={steps} must be at least 2")
    out = {}
    for kind in kinds:
        extra: dict[str, float] = {}
        if kind in ("pink", "halfbeta", "colored"):
            extra["seq_len"] = steps
        elif kind == "perlin":
            extra["k_speed"] = k_speed
        noise = make_noise(kind, shape=(1, 2), seed=seed, **extra)
        env = ExplorationBox()
        obs, _ = env.reset(seed=seed)
        path = [obs]
        for _ in range(steps):
            obs, *_ = env.step(noise.sample()[0])
            path.append(obs)
        out[kind] = np.asarray(path)
    return out


def write_box_figure(
    out_path: str | Path,
    steps: int = 1000,
    seed: int = 0,
    bins: int = 20,
    k_speed: float = DEFAULT_K_SPEED,
) -> dict[str, float]:
    """Write figure 1's analogue as a PNG: one panel per noise, its coverage in the title.

    :param out_path: the PNG to write (its folder is created).
    :param steps: the length of each trajectory.
    :param seed: the seed of every noise.
    :param k_speed: Perlin's speed.
    :param bins: the coverage grid is ``bins x bins`` cells of the box.
    :return: noise kind -> coverage, the fraction of grid cells the particle visited.
    """
    with extra_needed("perlin_rl.figures", "figures"):
        import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = box_trajectories(BOX_NOISES, steps, seed, k_speed)
    env = ExplorationBox()
    covered = {k: float(coverage(p, env.low, env.high, bins)) for k, p in paths.items()}
    fig, axes = plt.subplots(1, len(paths), figsize=(3.2 * len(paths), 3.4))
    for ax, (kind, path) in zip(axes, paths.items(), strict=True):
        ax.plot(path[:, 0], path[:, 1], lw=0.8)
        ax.plot(*path[0], "ko", ms=4)
        ax.set(xlim=(env.low[0], env.high[0]), ylim=(env.low[1], env.high[1]), aspect="equal")
        label = f"perlin (k_speed {k_speed:g})" if kind == "perlin" else kind
        ax.set_title(f"{label}: coverage {covered[kind]:.0%}")
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(f"A particle driven by each noise in the exploration box ({steps} steps)")
    fig.tight_layout()
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return covered
