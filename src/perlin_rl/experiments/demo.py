"""What `perlin-rl demo` (and `make demo`) runs: the noise figures, then a small real sweep.

Figures 5, 2 and 1 analogues, a MountainCarContinuous sweep of Perlin against white noise
with 2 seeds on a short budget, and its report; a few minutes on 2 cores.
"""

from __future__ import annotations

from pathlib import Path

from perlin_rl.experiments.config.parsing import validate
from perlin_rl.experiments.config.sweep_config import SweepConfig

# Kept equal to experiments/demo.yaml (a test checks it), which reruns the sweep alone.
DEMO_SWEEP = {
    "envs": ["MountainCarContinuous-v0"],
    "noises": ["perlin", "white"],
    "seeds": 2,
    "timesteps": 40960,
    "eval_every": 8192,
    "eval_episodes": 4,
}


def demo_config() -> SweepConfig:
    """Return the demo's sweep config.

    :return: MountainCarContinuous-v0, perlin and white, seeds 0 and 1, 40960 steps each
    """
    return validate(SweepConfig, DEMO_SWEEP)


def run_demo(out: str | Path = "demo-out", workers: int | None = None) -> Path:
    """Write the demo's figures, run its sweep (resumable) and write the sweep's report.

    :param out: the output dir: noise/ (figures 5 and 2), box_figure.png (figure 1),
        sweep/ (the sweep's store, logs, report.md and figures)
    :param workers: runs at once, None = the CPU count
    :return: the path of the report
    """
    from perlin_rl.experiments.report.writer import write_report
    from perlin_rl.experiments.sweep.output_dir import output_dir
    from perlin_rl.experiments.sweep.runner import run_sweep
    from perlin_rl.figures.box_figure import write_box_figure
    from perlin_rl.figures.noise_demo import write_noise_figures

    out = output_dir(out)
    write_noise_figures(out / "noise", seed=0)
    print(f"figures 5 and 2: {out / 'noise'}")
    coverage = write_box_figure(out / "box_figure.png", seed=0)
    shares = ", ".join(f"{kind} {share:.0%}" for kind, share in coverage.items())
    print(f"figure 1: {out / 'box_figure.png'} (coverage: {shares})")
    summary = run_sweep(demo_config(), out / "sweep", workers=workers)
    if summary.interrupted:
        raise KeyboardInterrupt
    return write_report(out / "sweep")
