"""The noise subcommands of the CLI through `main`: noise-demo, fit-normalizer, bad input."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from perlin_rl.cli import build_parser, main

SRC = Path(__file__).resolve().parents[1] / "src"


def test_fit_normalizer_prints_coefficients_and_moments(capsys):
    assert main(["fit-normalizer", "--degree", "3", "--moments", "4", "--samples", "20000"]) == 0
    out = capsys.readouterr().out
    assert "degree 3, 4 moments matched" in out
    assert "c1=" in out and "c3=" in out
    assert "moment  measured  N(0,1)" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["fit-normalizer", "--degree", "2"], "degree must be an odd integer >= 1"),
        (["fit-normalizer", "--moments", "1"], "moments must be an integer >= 2"),
        (["fit-normalizer", "--samples", "5"], "samples must be an integer >= 10000"),
    ],
)
def test_bad_input_is_one_error_line_and_status_2(capsys, argv, message):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith(f"perlin-rl {argv[0]}: error: {message}")


def test_noise_demo_writes_figures_and_table(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["noise-demo", "--out", str(out), "--seed", "1"]) == 0
    for name in ("figure5_noises.png", "figure2_perlin.png", "noise_stats.csv"):
        assert (out / name).stat().st_size > 1000 or name.endswith(".csv")
    table = (out / "noise_stats.md").read_text()
    assert "| Perlin |" in table and "| White |" in table
    assert "lag-1 autocorr" in capsys.readouterr().out


def test_noise_demo_refuses_a_file_as_out(tmp_path, capsys):
    target = tmp_path / "file"
    target.write_text("x")
    assert main(["noise-demo", "--out", str(target)]) == 2
    assert "is not a directory" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["noise-demo", "fit-normalizer"])
def test_help_exits_zero(command, capsys):
    with pytest.raises(SystemExit) as exit_info:
        build_parser().parse_args([command, "--help"])
    assert exit_info.value.code == 0
    assert command in capsys.readouterr().out


# What `pip install "perlin-rl[figures]"` leaves out. The finder answers for each as an absent
# module would; the script first checks that it does, then runs noise-demo on a small table.
NOT_INSTALLED = ("pydantic", "rliable", "torch", "stable_baselines3", "jax")
WITHOUT_THE_HARNESS = """
import sys


class NotInstalled:
    def find_spec(self, name, path=None, target=None):
        if name.partition(".")[0] in {blocked!r}:
            raise ModuleNotFoundError(f"No module named {{name!r}}", name=name)
        return None


sys.meta_path.insert(0, NotInstalled())
for name in {blocked!r}:
    try:
        __import__(name)
    except ModuleNotFoundError:
        continue
    sys.exit(f"{{name}} could be imported")
from perlin_rl.cli import main
from perlin_rl.figures import noise_demo

noise_demo.STATS_SHAPE, noise_demo.HISTOGRAM_STEPS = (2, 2), 200
sys.exit(main(["noise-demo", "--out", {out!r}]))
"""


def test_noise_demo_runs_without_the_harness_torch_or_jax(tmp_path):
    out = tmp_path / "demo"
    script = WITHOUT_THE_HARNESS.format(blocked=NOT_INSTALLED, out=str(out))
    result = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(SRC)},
        timeout=300,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stderr == ""
    assert (out / "figure5_noises.png").stat().st_size > 1000
    assert (out / "figure2_perlin.png").stat().st_size > 1000
    assert "over 4 rollouts of 200 steps" in (out / "noise_stats.md").read_text()
