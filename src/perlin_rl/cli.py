"""The `perlin-rl` command line: one argparse subcommand per task of the project.

Each subcommand is added by a small `_add_<name>` function that sets `func`; `main` runs it.
"""

from __future__ import annotations

import argparse
import signal
import sqlite3
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, TypeGuard

import perlin_rl
from perlin_rl.extras import MissingExtraError

if TYPE_CHECKING:
    from perlin_rl.experiments.store.schema import DamagedStoreError
    from perlin_rl.experiments.sweep.driver import SweepSummary


def _run_noise_demo(args: argparse.Namespace) -> int:
    from perlin_rl.figures.noise_demo import write_noise_figures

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
        "and the moments it reaches. The defaults reproduce the shipped fit.",
    )
    parser.add_argument("--degree", type=int, default=1, help="odd polynomial degree M (default 1)")
    parser.add_argument(
        "--moments", type=int, default=2, help="number k of moments matched (default 2)"
    )
    parser.add_argument(
        "--samples", type=int, default=4_000_000, help="Perlin samples fitted on (default 4e6)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the samples (default 0)")
    parser.set_defaults(func=_run_fit_normalizer)


def _steps(text: str) -> int:
    """Parse a number of steps: an int or an integral float such as 1e5 (argparse type)."""
    try:
        value = float(text.replace("_", ""))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a whole number of steps, got {text!r}"
        ) from None
    if not value.is_integer():
        raise argparse.ArgumentTypeError(f"expected a whole number of steps, got {text!r}")
    return int(value)


_TIMESTEPS_HELP = (
    "training steps per run, summed over the envs (default 1e6; 1e5 is fine). Training stops "
    "at the first rollout boundary at or past it (a multiple of n_steps x n_envs), where the "
    "final evaluation is logged"
)


def _finish(summary: SweepSummary, out: str) -> int:
    print(
        f"{summary.complete}/{summary.total} runs complete, {summary.failed} failed, "
        f"{summary.pending} to do; store {Path(out) / 'results.sqlite'}; "
        f"report: perlin-rl report {out}"
    )
    if summary.interrupted:
        return 130
    return 1 if summary.failed or summary.pending else 0


def _run_train(args: argparse.Namespace) -> int:
    from perlin_rl.experiments.config.parsing import apply_assignments, validate
    from perlin_rl.experiments.config.run_config import RunConfig
    from perlin_rl.experiments.engines.sb3_engine import check_action_spaces
    from perlin_rl.experiments.sweep.output_dir import check_output_dir
    from perlin_rl.experiments.sweep.runner import train

    check_output_dir(args.out)
    flags = {"env": args.env, "noise": {"kind": args.noise}, "seed": args.seed}
    if args.timesteps is not None:
        flags["timesteps"] = args.timesteps
    config = validate(RunConfig, apply_assignments(flags, args.set))
    check_action_spaces([config.env])
    try:
        summary = train(config, args.out)
    except KeyboardInterrupt:
        # Ctrl-C, or SIGTERM, which `train` turns into KeyboardInterrupt.
        print("interrupted: rerun the same command to train the run again", file=sys.stderr)
        return 130
    except sqlite3.Error as error:
        return _store_failed(args.command, error)
    return _finish(summary, args.out)


def _store_failed(command: str, error: sqlite3.Error) -> int:
    # A write that failed after the store was opened and checked (a full disk, a lost mount).
    print(
        f"perlin-rl {command}: the store could not be written ({error}); finished runs are "
        "kept, rerun to resume",
        file=sys.stderr,
    )
    return 1


def _add_set_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a config key, dotted for nesting, a number indexing a list (e.g. "
        "eval_every=5000, algo_kwargs.n_steps=64, noises.0.noise_kwargs.k_speed=0.1 for the "
        "first of --noises; noise.noise_kwargs.k_speed=0.1 in train); values are YAML; "
        "repeatable",
    )


def _add_train(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "train",
        help="train one run (env, noise, seed) with its suite's preset",
        description="Train PPO on one env with one noise and seed, in this process with a "
        "progress bar, evaluating every eval_every steps; records go to OUT/results.sqlite, "
        "TensorBoard logs to OUT/tb/.",
    )
    parser.add_argument("--env", required=True, help="env id, e.g. MountainCarContinuous-v0")
    parser.add_argument("--noise", required=True, help="noise kind, e.g. perlin, white, gsde")
    parser.add_argument("--seed", type=int, default=0, help="seed (default 0)")
    parser.add_argument("--timesteps", type=_steps, help=_TIMESTEPS_HELP)
    _add_set_option(parser)
    parser.add_argument("--out", required=True, help="output dir")
    parser.set_defaults(func=_run_train)


def _run_sweep(args: argparse.Namespace) -> int:
    from perlin_rl.experiments.config.parsing import build_sweep_config
    from perlin_rl.experiments.engines.sb3_engine import check_action_spaces
    from perlin_rl.experiments.sweep.output_dir import check_output_dir
    from perlin_rl.experiments.sweep.runner import run_sweep

    check_output_dir(args.out)
    noises = None if args.noises is None else [n.strip() for n in args.noises.split(",")]
    values = {
        "suites": args.suite,
        "envs": args.env,
        "noises": noises,
        "seeds": args.seeds,
        "timesteps": args.timesteps,
    }
    config = build_sweep_config(args.config, values, args.set)
    check_action_spaces(config.all_envs())
    try:
        summary = run_sweep(
            config,
            args.out,
            backend=args.backend,
            workers=args.workers,
            ray_address=args.ray_address,
            retry_failed=args.retry_failed,
            only_envs=args.only_env,
        )
    except sqlite3.Error as error:
        return _store_failed(args.command, error)
    return _finish(summary, args.out)


def _add_sweep(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "sweep",
        help="run (or resume) a grid of envs x noises x seeds into one results store",
        description="Run every (env, noise, seed) of a grid on a local process pool or Ray. "
        "Rerunning the same sweep skips complete runs and reruns interrupted ones; Ctrl-C "
        "stops cleanly. Flags override the --config file; --set overrides both.",
    )
    parser.add_argument("--suite", action="extend", nargs="+", help="suite(s) whose envs are run")
    parser.add_argument("--env", action="extend", nargs="+", help="env id(s) to run")
    parser.add_argument("--noises", help="comma-separated noise kinds, e.g. perlin,white,gsde")
    parser.add_argument("--seeds", type=int, help="number of seeds (seeds 0..N-1)")
    parser.add_argument("--timesteps", type=_steps, help=_TIMESTEPS_HELP)
    parser.add_argument("--config", help="YAML file of the sweep config")
    _add_set_option(parser)
    parser.add_argument(
        "--backend",
        default="local",
        help="local (process pool, default), ray, or jax (each env's seeds and noises vmapped "
        "in one program, on one XLA device per core; needs perlin-rl[jax-trainer]); a backend "
        "refuses the options it does not take",
    )
    parser.add_argument("--workers", type=int, help="runs at once (local, ray; default: CPU count)")
    parser.add_argument(
        "--ray-address",
        help="address of a running Ray cluster (ray; default: start a local Ray)",
    )
    parser.add_argument(
        "--retry-failed",
        action="store_true",
        help="also rerun the runs that failed (every backend)",
    )
    parser.add_argument(
        "--only-env",
        action="extend",
        nargs="+",
        metavar="ENV",
        help="run only these envs of the sweep now (e.g. a suite's cheap tasks first); the "
        "store keeps the whole grid, a later command without the flag runs the rest, and the "
        "exit status is 1 while runs are left to do",
    )
    parser.add_argument("--out", required=True, help="output dir")
    parser.set_defaults(func=_run_sweep)


def _run_report(args: argparse.Namespace) -> int:
    if args.figure is None:
        if len(args.dirs) > 1 or args.against or args.to is not None:
            raise ValueError(
                f"the sweep report reads one DIR and writes into it, got {len(args.dirs)} DIRs"
                f"{', --against' if args.against else ''}{', --to' if args.to else ''}; "
                "choose one of: --figure 7, 8, 9 to read several"
            )
        from perlin_rl.experiments.report.writer import write_report

        print(write_report(args.dirs[0], reps=args.reps))
        return 0
    if args.against and args.figure == "9":
        raise ValueError(
            "--against is for --figure 7 and 8 only, got --figure 9 (figure 9 pools every "
            "engine: name all the stores among the DIRs)"
        )
    if args.figure == "7":
        from perlin_rl.experiments.report.paired import write_figure7

        print(write_figure7(args.dirs, args.against, args.to, reps=args.reps))
    elif args.figure == "8":
        from perlin_rl.experiments.report.suites import write_figure8

        print(write_figure8(args.dirs, args.to, reps=args.reps, against=args.against))
    else:
        from perlin_rl.experiments.report.suites import write_figure9

        print(write_figure9(args.dirs, args.to))
    return 0


def _add_report(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "report",
        help="write DIR/report.md and DIR/figures/ from a results store",
        description="Tables (IQM and 95% stratified-bootstrap CIs of final return, success "
        "and MSJ per env and noise), learning curves, MSJ bars and per-suite normalised "
        "returns, from DIR/results.sqlite alone. With --figure, the analysis of a figure "
        "from one or more stores: 7 (the mazes: per arm success, exact McNemar tests by seed "
        "with Holm's correction, Fisher's tests --against another engine), 8 (per task IQM "
        "and sign tests by seed, rank-sum tests --against another engine) or 9 (returns "
        "normalised to the best noise per suite and over suites), written to TO/figureN.md.",
    )
    parser.add_argument("dirs", nargs="+", metavar="DIR", help="output dir of a sweep or train run")
    parser.add_argument(
        "--reps", type=int, default=2000, help="bootstrap replications (default 2000)"
    )
    parser.add_argument(
        "--figure", choices=("7", "8", "9"), help="the analysis of a figure over the DIRs"
    )
    parser.add_argument(
        "--against",
        nargs="+",
        default=[],
        metavar="DIR",
        help="with --figure 7 or 8: another engine's stores of the same tasks (unpaired tests)",
    )
    parser.add_argument(
        "--to", metavar="DIR", help="with --figure: the dir to write into (default: the first DIR)"
    )
    parser.set_defaults(func=_run_report)


def _run_demo(args: argparse.Namespace) -> int:
    from perlin_rl.experiments.demo import run_demo

    try:
        report = run_demo(args.out, workers=args.workers)
    except KeyboardInterrupt:
        print("interrupted: rerun perlin-rl demo to resume its sweep", file=sys.stderr)
        return 130
    print(f"demo report: {report}")
    return 0


def _add_demo(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "demo",
        help="figures 5 and 1, then a small real sweep and its report (what make demo runs)",
        description="Write the noise figures (figure 5 and 2) and the exploration box figure "
        "(figure 1), run a small sweep (MountainCarContinuous, perlin vs white, 2 seeds) and "
        "write its report; prints where the report is.",
    )
    parser.add_argument("--out", default="demo-out", help="output dir (default demo-out)")
    parser.add_argument("--workers", type=int, help="runs at once (default: CPU count)")
    parser.set_defaults(func=_run_demo)


def build_parser() -> argparse.ArgumentParser:
    """Build the `perlin-rl` parser with every subcommand.

    :return: the argument parser; each subcommand stores its handler in `func`
    """
    parser = argparse.ArgumentParser(
        prog="perlin-rl",
        description="Perlin noise for exploration in reinforcement learning.",
    )
    parser.add_argument("--version", action="version", version=f"perlin-rl {perlin_rl.__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_noise_demo(subparsers)
    _add_fit_normalizer(subparsers)
    _add_train(subparsers)
    _add_sweep(subparsers)
    _add_report(subparsers)
    _add_demo(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the `perlin-rl` command line.

    :param argv: the arguments without the program name (None = `sys.argv[1:]`)
    :return: the exit status: 0 on success, 2 on bad input or a missing extra (reported on one
        stderr line)
    """
    args = build_parser().parse_args(argv)
    try:
        status = args.func(args)
    except (ValueError, MissingExtraError) as error:
        if _is_damaged_store(error):
            print(
                f"perlin-rl {args.command}: error: {error}; {_way_forward(error, args)}",
                file=sys.stderr,
            )
            return 2
        print(f"perlin-rl {args.command}: error: {error}", file=sys.stderr)
        return 2
    if status == 130 and argv is None:
        # The `perlin-rl` process stopped on a signal and now exits 130: a late copy of the
        # same request (`timeout` signals the child, then its group) must not kill it on the
        # way out (interpreter shutdown puts Python's handlers back to the default).
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
    return status


def _is_damaged_store(error: Exception) -> TypeGuard[DamagedStoreError]:
    # Only a command that opened a store raises it, so the others need not import the harness
    # (and its `experiments` extra) to tell.
    store = sys.modules.get("perlin_rl.experiments.store.schema")
    return store is not None and isinstance(error, store.DamagedStoreError)


def _way_forward(error: DamagedStoreError, args: argparse.Namespace) -> str:
    writes = getattr(args, "out", None) is not None
    steps = ["start afresh with another --out"] if writes else []
    if error.salvageable:
        steps.append(f"salvage its rows with `sqlite3 {error.path} .recover`")
    elif not writes:
        steps.append("it holds no results perlin-rl can report")
    return f"{' or '.join(steps)} (docs/harness.md, Troubleshooting)"


if __name__ == "__main__":
    sys.exit(main())
