"""The `perlin-rl` command line: one argparse subcommand per task of the project.

Each subcommand is added by a small `_add_<name>` function that sets `func`; `main` runs it.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path


def _run_noise_demo(args: argparse.Namespace) -> int:
    from perlin_rl.experiments.noise_demo import write_noise_figures

    table = write_noise_figures(Path(args.out), seed=args.seed)
    print(table.read_text(), end="")
    print(f"wrote figures and table to {args.out}")
    return 0


def _add_noise_demo(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "noise-demo",
        help="write the paper's figure 5 and figure 2 and a table of noise statistics",
        description="Write figure 5 (trajectories and histograms of every noise), figure 2 "
        "(1-D and 2-D Perlin noise) as PNG and a table of each kind's empirical mean, std, "
        "lag-1 autocorrelation and mean squared jerk.",
    )
    parser.add_argument("--out", required=True, help="directory to write the files into")
    parser.add_argument("--seed", type=int, default=0, help="seed of every noise (default 0)")
    parser.set_defaults(func=_run_noise_demo)


def _run_fit_normalizer(args: argparse.Namespace) -> int:
    from perlin_rl.noise.normalize import fit_normalizer

    fit = fit_normalizer(
        degree=args.degree, n_moments=args.moments, n_samples=args.samples, seed=args.seed
    )
    print(fit.describe())
    return 0


def _add_fit_normalizer(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "fit-normalizer",
        help="refit the polynomial normaliser of Perlin noise and print its coefficients",
        description="Fit the odd polynomial that maps Perlin samples along the process's "
        "sampling lines to N(0, 1) moments (paper section 3.2) and print the coefficients "
        "and the moments it reaches.",
    )
    parser.add_argument("--degree", type=int, default=1, help="polynomial degree M (default 1)")
    parser.add_argument(
        "--moments", type=int, default=4, help="number k of moments matched (default 4)"
    )
    parser.add_argument(
        "--samples", type=int, default=2_000_000, help="Perlin samples fitted on (default 2e6)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the samples (default 0)")
    parser.set_defaults(func=_run_fit_normalizer)


def build_parser() -> argparse.ArgumentParser:
    """Build the `perlin-rl` parser with every subcommand.

    :return: the argument parser; each subcommand stores its handler in `func`
    """
    parser = argparse.ArgumentParser(
        prog="perlin-rl",
        description="Perlin noise for exploration in reinforcement learning.",
    )
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_noise_demo(subparsers)
    _add_fit_normalizer(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the `perlin-rl` command line.

    :param argv: the arguments without the program name (None = `sys.argv[1:]`)
    :return: the exit status: 0 on success, 2 on bad input (reported on one stderr line)
    """
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ValueError as error:
        print(f"perlin-rl {args.command}: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
