"""Every script of examples/ runs as a script (``__main__``, its own argv), on a reduced budget.

In this process rather than one subprocess each: torch and SB3 are imported once, not six times.
"""

from __future__ import annotations

import os
import re
import runpy
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

# Each example's reduced-budget arguments; a new example must be added here.
ARGS = {
    "noise_trace.py": ["--steps", "300", "--out", "trace.png"],
    "ppo_pendulum.py": ["--timesteps", "1024"],
    "sac_td3_pendulum.py": ["--timesteps", "100"],
    "sbx_sac_pendulum.py": ["--timesteps", "100"],
    "custom_noise.py": ["--timesteps", "1024"],
    "cleanrl_ppo.py": ["--total-timesteps", "2048", "--update-epochs", "2"],
    "sweep_report.py": [
        "--env", "Pendulum-v1", "--timesteps", "2048", "--seeds", "1", "--eval-every", "2048",
        "--eval-episodes", "1", "--out", "sweep",
    ],
}  # fmt: skip


@pytest.fixture
def run_example(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
):
    """Run an example in tmp_path with its test arguments; return what it printed."""

    def run(name: str) -> str:
        monkeypatch.chdir(tmp_path)
        monkeypatch.setattr(sys, "argv", [name, *ARGS[name]])
        runpy.run_path(str(EXAMPLES / name), run_name="__main__")
        return capsys.readouterr().out

    return run


def test_every_example_is_tested() -> None:
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(ARGS)


def test_noise_trace_plots_a_smooth_and_a_white_trace(run_example, tmp_path: Path) -> None:
    out = run_example("noise_trace.py")
    lag1 = {
        m["label"]: float(m["corr"])
        for m in re.finditer(r"^(?P<label>\w+).*lag-1 corr (?P<corr>-?[\d.]+)", out, re.M)
    }
    # 300 steps: the white estimate has std about 1/sqrt(300) = 0.06 around 0.
    assert abs(lag1["white"]) < 0.25
    assert lag1["perlin"] > 0.3
    assert (tmp_path / "trace.png").stat().st_size > 10_000


@pytest.mark.slow
def test_ppo_pendulum_both_ways_train_the_same_model(run_example) -> None:
    returns = re.findall(r"return (-?[\d.]+ \+- [\d.]+)", run_example("ppo_pendulum.py"))
    assert len(returns) == 2
    # Same seed, same policy, same noise: make_model and the plain constructor are one model.
    assert returns[0] == returns[1]


@pytest.mark.slow
def test_sac_and_td3_with_perlin_noise(run_example) -> None:
    out = run_example("sac_td3_pendulum.py")
    assert re.search(r"^SAC: return -[\d.]+", out, re.M)
    assert re.search(r"^TD3: return -[\d.]+", out, re.M)


@pytest.mark.slow
def test_sbx_sac_with_perlin_noise_saves_and_loads(run_example) -> None:
    out = run_example("sbx_sac_pendulum.py")
    assert "noise: NoiseStreams(kind='perlin', k_speed=0.33, n_envs=1)" in out
    assert re.search(r"^SAC \(sbx\): return -[\d.]+", out, re.M)


@pytest.mark.slow
def test_custom_noise_process_plugged_into_ppo(run_example) -> None:
    assert "PPO with HeldNoise(hold=8): return" in run_example("custom_noise.py")


@pytest.mark.slow
def test_cleanrl_style_ppo_loop(run_example) -> None:
    out = run_example("cleanrl_ppo.py")
    # 2 rollouts of 4 envs x 256 steps; Pendulum's episodes are 200 steps: 4 then 8 episodes.
    assert re.findall(r"^episodes (\d+)", out, re.M) == ["4", "8"]


@pytest.mark.slow
def test_sweep_and_report_from_python(run_example, tmp_path: Path) -> None:
    out = run_example("sweep_report.py")
    assert "2/2 runs complete, 0 failed" in out
    report = (tmp_path / "sweep" / "report.md").read_text()
    assert "| Pendulum-v1 | perlin | 1 |" in report
    assert "| Pendulum-v1 | white | 1 |" in report


@pytest.mark.parametrize("steps", ["-5", "1", "x"])
def test_noise_trace_refuses_a_bad_step_count_in_one_line(steps, tmp_path: Path) -> None:
    script = EXAMPLES / "noise_trace.py"
    done = subprocess.run(
        [sys.executable, str(script), "--steps", steps],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert f"argument --steps: expected a whole number of steps >= 2, got '{steps}'" in done.stderr
    assert list(tmp_path.iterdir()) == []


QUIET = ["ppo_pendulum.py", "sac_td3_pendulum.py", "custom_noise.py", "../bench/jax_training.py"]


@pytest.mark.parametrize("name", QUIET)
def test_an_example_prints_no_gym_banner(name: str, tmp_path: Path) -> None:
    # In a process of its own: the banner is printed on the first import of gym only. --help
    # exits after every module-level import.
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / name), "--help"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    assert done.returncode == 0, done.stderr
    assert "Gym has been unmaintained" not in done.stderr + done.stdout
