"""The distribution: sdist and wheel build, pass `twine check`, and work in fresh virtualenvs.

The virtualenvs are offline and fast: the wheel is installed with pip (no index, no deps) into
a venv without site-packages of its own, and the dependencies of the extras under test are
made importable from this test run's environment, but only the distributions that the
wheel's own metadata requires (followed recursively). A dependency the metadata forgets is
missing there, and a core that pulled torch in would fail to import.
"""

from __future__ import annotations

import importlib.metadata
import json
import os
import shutil
import subprocess
import sys
import tomllib
import venv
import zipfile
from email import message_from_bytes
from email.message import Message
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
NAME = "perlin-rl"
pytestmark = pytest.mark.slow


def _run(*args: str | Path, **kwargs: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(a) for a in args], capture_output=True, text=True, timeout=600, **kwargs
    )


@pytest.fixture(scope="module")
def dist(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Build the sdist, then the wheel from it, from a copy of the tree (the tree stays clean)."""
    tree = tmp_path_factory.mktemp("tree")
    for name in ("pyproject.toml", "README.md", "CHANGELOG.md"):
        shutil.copy(ROOT / name, tree / name)
    shutil.copytree(ROOT / "src", tree / "src", ignore=shutil.ignore_patterns("__pycache__"))
    out = tree / "dist"
    build = _run(sys.executable, "-m", "build", "--no-isolation", "--outdir", out, tree)
    assert build.returncode == 0, build.stderr[-2000:]
    return out


def _wheel(dist: Path) -> Path:
    (wheel,) = dist.glob("*.whl")
    return wheel


def test_build_makes_sdist_and_wheel_that_twine_accepts(dist: Path):
    names = sorted(p.name for p in dist.iterdir())
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert names == [f"perlin_rl-{version}-py3-none-any.whl", f"perlin_rl-{version}.tar.gz"]
    check = _run(sys.executable, "-m", "twine", "check", "--strict", *dist.iterdir())
    assert check.returncode == 0, check.stdout + check.stderr
    assert check.stdout.count("PASSED") == 2


def test_wheel_ships_every_package_file_and_the_command(dist: Path):
    with zipfile.ZipFile(_wheel(dist)) as wheel:
        shipped = set(wheel.namelist())
        entry_points = next(n for n in shipped if n.endswith("entry_points.txt"))
        scripts = wheel.read(entry_points).decode()
    package = ROOT / "src" / "perlin_rl"
    wanted = {
        f"perlin_rl/{p.relative_to(package).as_posix()}"
        for p in package.rglob("*")
        if p.is_file() and "__pycache__" not in p.parts
    }
    # The normaliser data, every YAML the package holds, every module.
    assert "perlin_rl/noise/data/normalizers.json" in wanted
    assert wanted <= shipped, sorted(wanted - shipped)
    assert "perlin-rl = perlin_rl.cli:main" in scripts


def _requirements(metadata: Message | importlib.metadata.PackageMetadata, extras: set[str]) -> list:
    """The requirements in a distribution's metadata that apply with `extras` on this Python."""
    wanted = []
    for line in metadata.get_all("Requires-Dist") or []:
        req = Requirement(line)
        if req.marker is None or any(
            req.marker.evaluate({"extra": extra}) for extra in extras | {""}
        ):
            wanted.append(req)
    return wanted


def _closure(wheel: Path, extras: set[str]) -> dict[str, importlib.metadata.Distribution]:
    """Every installed distribution the wheel needs with `extras`, checked against its range."""
    with zipfile.ZipFile(wheel) as archive:
        meta = next(n for n in archive.namelist() if n.endswith(".dist-info/METADATA"))
        own = message_from_bytes(archive.read(meta))
    todo = _requirements(own, extras)
    found: dict[str, importlib.metadata.Distribution] = {}
    seen_extras: dict[str, set[str]] = {}
    while todo:
        req = todo.pop()
        name = canonicalize_name(req.name)
        if name == NAME:
            todo += _requirements(own, set(req.extras))
            continue
        if name in found and set(req.extras) <= seen_extras[name]:
            continue
        dist = importlib.metadata.distribution(req.name)
        installed = dist.version.split("+")[0]
        assert req.specifier.contains(installed, prereleases=True), (
            f"the lock's {req.name} {dist.version} is outside the range {req}"
        )
        found[name] = dist
        seen_extras[name] = seen_extras.get(name, set()) | set(req.extras)
        todo += _requirements(dist.metadata, seen_extras[name])
    return found


def _link_dists(dists: dict[str, importlib.metadata.Distribution], into: Path) -> None:
    """Symlink each distribution's top-level files (from its RECORD) into one directory."""
    into.mkdir()
    for dist in dists.values():
        tops = {Path(str(f)).parts[0] for f in dist.files or [] if not str(f).startswith("..")}
        base = Path(str(dist.locate_file("")))
        for top in tops:
            if (base / top).exists() and not (into / top).exists():
                (into / top).symlink_to(base / top)


def _fresh_venv(root: Path, wheel: Path, extras: set[str]) -> Path:
    """A venv with the wheel pip-installed and exactly the dependencies `extras` need."""
    venv.EnvBuilder(with_pip=False).create(root)
    python = root / "bin" / "python"
    install = _run(
        sys.executable,
        "-m",
        "pip",
        "--python",
        python,
        "install",
        "--quiet",
        "--no-deps",
        "--no-index",
        "--no-cache-dir",
        wheel,
    )
    assert install.returncode == 0, install.stderr
    deps = root / "deps"
    _link_dists(_closure(wheel, extras), deps)
    (site,) = (root / "lib").glob("python3*/site-packages")
    (site / "_deps.pth").write_text(f"{deps}\n")
    check = _run(sys.executable, "-m", "pip", "--python", python, "check")
    assert check.returncode == 0, check.stdout
    return python


def _clean_env() -> dict[str, str]:
    return {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}


CORE_SCRIPT = """
import json, sys
import perlin_rl, perlin_rl.metrics, perlin_rl.noise
from perlin_rl.metrics import coverage, mean_squared_jerk
from perlin_rl.noise import NOISE_KINDS, make_noise

samples = {}
for kind in NOISE_KINDS:
    proc = make_noise(kind, (2, 3), seed=0)
    run = [proc.sample() for _ in range(50)]
    proc.reset([0])
    samples[kind] = float(sum(abs(x).mean() for x in run))
import numpy as np
walk = np.cumsum(np.random.default_rng(0).standard_normal((100, 2)), axis=0)
heavy = sorted(m for m in ("torch", "gymnasium", "stable_baselines3", "scipy.optimize",
                           "scipy.stats", "rliable", "matplotlib") if m in sys.modules)
print(json.dumps({"version": perlin_rl.__version__, "kinds": samples, "heavy": heavy,
                  "jerk": float(mean_squared_jerk(walk)), "file": perlin_rl.__file__}))
"""


def test_core_alone_samples_every_noise_without_heavy_imports(dist: Path, tmp_path: Path):
    wheel = _wheel(dist)
    python = _fresh_venv(tmp_path / "venv", wheel, set())
    deps = sorted(p.name for p in (tmp_path / "venv" / "deps").iterdir())
    assert not any(p.startswith(("torch", "gymnasium", "stable_baselines3")) for p in deps)
    result = _run(python, "-c", CORE_SCRIPT, env=_clean_env(), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    out = json.loads(result.stdout)
    from perlin_rl.noise import NOISE_KINDS

    assert sorted(out["kinds"]) == sorted(NOISE_KINDS)
    assert all(v > 0 for v in out["kinds"].values())
    assert out["heavy"] == []
    assert out["file"].startswith(str(tmp_path / "venv"))
    assert out["version"] == wheel.name.split("-")[1]
    # The parts of the extras say which extra to install, in Python and on the command line.
    blocked = _run(python, "-c", "import perlin_rl.sb3", env=_clean_env(), cwd=tmp_path)
    assert 'pip install "perlin-rl[sb3]"' in blocked.stderr.splitlines()[-1]
    cli = _run(tmp_path / "venv" / "bin" / "perlin-rl", "report", tmp_path, env=_clean_env())
    assert cli.returncode == 2
    assert cli.stderr.count("\n") == 1
    assert 'pip install "perlin-rl[experiments]"' in cli.stderr


SB3_SCRIPT = """
import json, sys
import perlin_rl.noise
light = "torch" not in sys.modules
import gymnasium as gym
from perlin_rl.envs import REGISTERED_IDS, make_env
from perlin_rl.sb3 import make_model

box = gym.make(REGISTERED_IDS[0])
box.reset(seed=0)
env = make_env("Pendulum-v1", n_envs=2, seed=0)
model = make_model("PPO", env, noise="perlin", seed=0, n_steps=64, batch_size=64, n_epochs=2)
model.learn(256)
print(json.dumps({"light": light, "steps": model.num_timesteps,
                  "noise": type(model.policy.action_dist).__name__}))
"""


def test_sb3_extra_trains_ppo_with_perlin_noise_on_pendulum(dist: Path, tmp_path: Path):
    python = _fresh_venv(tmp_path / "venv", _wheel(dist), {"sb3"})
    result = _run(python, "-c", SB3_SCRIPT, env=_clean_env(), cwd=tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stderr == ""
    out = json.loads(result.stdout.splitlines()[-1])
    assert out == {"light": True, "steps": 256, "noise": "NoisyDiagGaussianDistribution"}
    # The harness is the `experiments` extra: its error names it.
    cli = _run(
        tmp_path / "venv" / "bin" / "perlin-rl",
        "train",
        "--env",
        "Pendulum-v1",
        "--noise",
        "perlin",
        "--out",
        str(tmp_path / "run"),
        env=_clean_env(),
    )
    assert cli.returncode == 2, cli.stderr
    assert cli.stderr.count("\n") == 1
    assert 'pip install "perlin-rl[experiments]"' in cli.stderr
    assert not (tmp_path / "run").exists()
