"""The noise subcommands of the CLI through `main`: noise-demo, fit-normalizer, bad input."""

import pytest

from perlin_rl.cli import build_parser, main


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
