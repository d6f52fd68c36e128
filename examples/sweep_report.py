"""A sweep and its report from Python: PPO with Perlin against white noise, over seeds.

The same as `perlin-rl sweep` then `perlin-rl report`: the runs go into a SQLite store in
`--out` (rerunning resumes it), and the report reads only that store.
Run: python examples/sweep_report.py [--timesteps 40960] [--seeds 2] [--out runs/example]
"""

from __future__ import annotations

import argparse

from perlin_rl.experiments import SweepConfig, run_sweep, write_report


def main() -> None:
    """Run the sweep on local worker processes and write its report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="MountainCarContinuous-v0", help="a perlin_rl env id")
    parser.add_argument("--timesteps", type=int, default=40_960)
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--eval-every", type=int, default=8192, help="steps between evaluations")
    parser.add_argument("--eval-episodes", type=int, default=4)
    parser.add_argument("--workers", type=int, default=None, help="runs at once (CPU count)")
    parser.add_argument("--out", default="runs/example")
    args = parser.parse_args()

    config = SweepConfig(
        envs=[args.env],  # or suites=["dmc"]; each env gets its suite's appendix C preset
        noises=["perlin", "white"],  # kinds, or {"name": ..., "kind": ..., "noise_kwargs": ...}
        seeds=args.seeds,
        timesteps=args.timesteps,
        eval_every=args.eval_every,  # also one at the start and one at the end
        eval_episodes=args.eval_episodes,  # per evaluation, deterministic and stochastic each
    )
    summary = run_sweep(config, args.out, backend="local", workers=args.workers)
    print(f"{summary.complete}/{summary.total} runs complete, {summary.failed} failed")
    report = write_report(args.out)
    print(f"report: {report}")
    print(report.read_text().split("\n## ")[1])  # the first section: the results table


if __name__ == "__main__":
    main()
