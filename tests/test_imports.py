"""Imports are quiet and cheap: the core pulls in nothing heavy, nothing prints, extras are named.

Each check runs in a fresh interpreter, as import side effects happen once per process.
"""

from __future__ import annotations

import ast
import importlib.metadata
import json
import os
import re
import subprocess
import sys
import tomllib
import warnings
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

import perlin_rl
from perlin_rl.cli import main
from perlin_rl.extras import EXTRA_MODULES, MissingExtraError, extra_needed, require_extra
from perlin_rl.silencers import (
    _DroppingStream,
    bullet_lines_dropped,
    glfw_display_error_ignored,
)

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
HEAVY = ("torch", "gymnasium", "stable_baselines3", "scipy.optimize", "scipy.stats", "rliable")


def _python(code: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=cwd, timeout=300
    )


@pytest.mark.parametrize("module", ["perlin_rl.noise", "perlin_rl.metrics"])
def test_core_imports_nothing_heavy_and_prints_nothing(module: str):
    code = (
        f"import json, sys, {module}\n"
        f"print(json.dumps(sorted(m for m in {HEAVY!r} if m in sys.modules)))"
    )
    result = _python(code)
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    assert json.loads(result.stdout) == []


@pytest.mark.slow
def test_no_module_of_the_package_prints_at_import():
    code = (
        "import importlib, pkgutil, perlin_rl\n"
        "for m in pkgutil.walk_packages(perlin_rl.__path__, 'perlin_rl.'):\n"
        "    importlib.import_module(m.name)\n"
    )
    result = _python(code)
    assert result.returncode == 0, result.stderr
    assert (result.stdout, result.stderr) == ("", "")


BLOCK = "import sys\nsys.modules[{name!r}] = None\n"


@pytest.mark.parametrize(
    ("blocked", "statement", "extra"),
    [
        ("torch", "import perlin_rl.sb3", "sb3"),
        ("stable_baselines3", "from perlin_rl.envs import make_env", "sb3"),
        ("rliable", "from perlin_rl.metrics import iqm", "experiments"),
        ("yaml", "import perlin_rl.experiments.config", "experiments"),
        ("matplotlib", "import perlin_rl.figures.noise_demo", "figures"),
    ],
)
def test_a_missing_extra_is_named_with_its_pip_install(blocked: str, statement: str, extra: str):
    result = _python(BLOCK.format(name=blocked) + statement)
    assert result.returncode == 1
    last = result.stderr.strip().splitlines()[-1]
    assert last.startswith("perlin_rl.extras.MissingExtraError: ")
    assert blocked in last
    assert last.endswith(f'pip install "perlin-rl[{extra}]"')


def test_the_cli_names_a_missing_extra_in_one_line_with_exit_2(tmp_path: Path):
    code = BLOCK.format(name="pydantic") + (
        "from perlin_rl.cli import main\n"
        "sys.exit(main(['train', '--env', 'Pendulum-v1', '--noise', 'perlin', '--out', 'run']))"
    )
    result = _python(code, cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr == (
        "perlin-rl train: error: perlin_rl.experiments needs pydantic (not installed): "
        'pip install "perlin-rl[experiments]"\n'
    )
    assert not (tmp_path / "run").exists()


def test_a_jax_dmc_sweep_without_envpool_names_its_extra_before_anything_is_written(
    tmp_path: Path,
):
    code = BLOCK.format(name="envpool") + (
        "from perlin_rl.cli import main\n"
        f"sys.exit(main(['sweep', '--config', {str(ROOT / 'experiments' / 'fig8b_dmc.yaml')!r}, "
        "'--backend', 'jax', '--out', 'out']))"
    )
    result = _python(code, cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.splitlines()[-1] == (
        "perlin-rl sweep: error: the jax engine's DMC tasks needs envpool (not installed): "
        'pip install "perlin-rl[envpool]"'
    )
    assert not (tmp_path / "out").exists()


def test_extra_needed_passes_other_import_errors_unchanged():
    with pytest.raises(ModuleNotFoundError) as caught, extra_needed("perlin_rl.sb3", "sb3"):
        import no_such_module  # noqa: F401
    assert not isinstance(caught.value, MissingExtraError)
    match = r'^perlin_rl.sb3 needs torch \(not installed\): pip install "perlin-rl\[sb3\]"$'
    with pytest.raises(MissingExtraError, match=match), extra_needed("perlin_rl.sb3", "sb3"):
        raise ModuleNotFoundError("No module named 'torch.nn'", name="torch.nn")
    require_extra("perlin_rl.experiments", "experiments")  # all installed here: no error


def test_the_extras_of_the_errors_are_those_of_pyproject():
    extras = PYPROJECT["project"]["optional-dependencies"]
    assert set(EXTRA_MODULES) <= set(extras)
    assert set(EXTRA_MODULES) | {"all", "dev"} <= set(extras)


def _pins() -> dict[str, str]:
    """The lock's pins, those installed without dependencies (`# no-deps:` lines) included."""
    pins = []
    for line in (ROOT / "requirements.lock").read_text().splitlines():
        if line.startswith("# no-deps:"):
            pins += line.removeprefix("# no-deps:").split()
        elif line and not line.startswith("#"):
            pins.append(line)
    pairs = (pin.split("==") for pin in pins)
    return {canonicalize_name(name): version for name, version in pairs}


def test_the_lock_lies_in_every_range_of_pyproject():
    project = PYPROJECT["project"]
    pins = _pins()
    requirements = list(project["dependencies"])
    for reqs in project["optional-dependencies"].values():
        requirements += reqs
    for line in requirements:
        req = Requirement(line)
        name = canonicalize_name(req.name)
        if name == "perlin-rl":
            continue
        assert name in pins, f"{req.name} is in pyproject.toml but not in requirements.lock"
        assert req.specifier.contains(pins[name].split("+")[0]), f"{name}=={pins[name]} vs {req}"


def test_the_version_comes_from_the_metadata(capsys: pytest.CaptureFixture[str]):
    assert perlin_rl.__version__ == importlib.metadata.version("perlin-rl")
    assert perlin_rl.__version__ == PYPROJECT["project"]["version"]
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out == f"perlin-rl {perlin_rl.__version__}\n"


def test_the_dropping_stream_drops_the_notice_alone(capsys: pytest.CaptureFixture[str]):
    stream = _DroppingStream(sys.stderr, frozenset({"Gym has been unmaintained"}))
    print("Gym has been unmaintained", file=stream)
    print("a real error", file=stream)
    stream.write("\n")
    assert capsys.readouterr().err == "a real error\n\n"


def test_glfw_display_error_alone_is_ignored():
    def warn(message: str) -> None:
        warnings.warn_explicit(message, UserWarning, "glfw/__init__.py", 921, module="glfw")

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with glfw_display_error_ignored():
            warn("(65550) b'X11: The DISPLAY environment variable is missing'")
            warn("(65544) b'another glfw error'")
    assert [str(w.message) for w in caught] == ["(65544) b'another glfw error'"]


def test_bullet_lines_alone_are_dropped(capfd: pytest.CaptureFixture[str]):
    with bullet_lines_dropped():
        os.write(1, b"pybullet build time: Jan 29 2025 23:17:20\nkept\nargv[0]=\n")
        os.write(2, b"argv[0]=\nkept too\n")
    out, err = capfd.readouterr()
    assert (out, err) == ("kept\n", "kept too\n")


# The newest version of each id: gymnasium warns (fairly) that an older one is out of date.
ONE_ENV_PER_SUITE = {
    "mountaincar": "mountaincar/MountainCarContinuous-v0",
    "mazes": "mazes/MazeStatic-v1",
    "mujocomaze": "mujocomaze/PointUMaze-v1",
    "d4rlmaze": "d4rlmaze/PointMaze_UMaze-v3",
    "dmc": "dmc/cartpole-swingup",
    "pybullet": "pybullet/HopperBulletEnv-v0",
    "metaworld": "metaworld/reach-v3",
}
TRAIN_ONE_PER_SUITE = """
import sys
from perlin_rl.cli import main
for i, env in enumerate({envs!r}):
    for stream in (sys.stdout, sys.stderr):
        print("=== " + env, file=stream, flush=True)
    flags = ["n_envs=1", "eval_every=32", "eval_episodes=1", "algo_kwargs.n_steps=32",
             "algo_kwargs.batch_size=32"]
    sets = [a for flag in flags for a in ("--set", flag)]
    code = main(["train", "--env", env, "--noise", "perlin", "--timesteps", "32", *sets,
                 "--out", f"run{{i}}"])
    assert code == 0, (env, code)
"""
OUR_LINES = (
    re.compile(r"^=== \S+$"),
    re.compile(r"^ *100% [━ ]+ 32/32 +\[.*\]$"),
    re.compile(r"^1/1 runs complete, 0 failed, 0 to do; store run\d/results\.sqlite; report: .*$"),
)


@pytest.mark.slow
def test_a_train_on_each_suite_prints_only_our_own_lines(tmp_path: Path):
    from perlin_rl.envs import SUITES

    assert set(ONE_ENV_PER_SUITE) == set(SUITES)
    suite_envs = tuple(ONE_ENV_PER_SUITE.values())
    result = _python(TRAIN_ONE_PER_SUITE.format(envs=suite_envs), cwd=tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    stderr = result.stderr.splitlines()
    assert stderr == [f"=== {env}" for env in suite_envs]
    foreign = [
        line
        for line in result.stdout.splitlines()
        if line.strip() and not any(p.match(line) for p in OUR_LINES)
    ]
    assert foreign == []
    assert result.stdout.count("1/1 runs complete") == len(suite_envs)


def test_a_suite_without_its_dependencies_names_the_envs_extra():
    from perlin_rl.envs.suites import Suite

    suite = Suite("x", ("t",), "base", "acceleration", ("no_such_module_xyz",), "no-such-pkg==1")
    with pytest.raises(MissingExtraError) as caught:
        suite.check_installed()
    assert str(caught.value) == (
        "suite 'x' needs no_such_module_xyz (not installed): pip install \"perlin-rl[envs]\", "
        "or only what it needs: pip install no-such-pkg==1"
    )


def _imports_of_the_package() -> dict[str, list[tuple[str, str]]]:
    # Module -> the (module, name) pairs it imports from the package, read from the source.
    src = ROOT / "src"
    found: dict[str, list[tuple[str, str]]] = {}
    for path in sorted((src / "perlin_rl").rglob("*.py")):
        module = ".".join(path.relative_to(src).with_suffix("").parts).removesuffix(".__init__")
        pairs = found.setdefault(module, [])
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("perlin_rl"):
                pairs += [(node.module, alias.name) for alias in node.names]
            elif isinstance(node, ast.Import):
                pairs += [(a.name, "") for a in node.names if a.name.startswith("perlin_rl.")]
    return found


def test_no_module_imports_another_modules_private_names():
    private = [
        f"{module} imports {name} from {source}"
        for module, pairs in _imports_of_the_package().items()
        for source, name in pairs
        if name.startswith("_") and not name.startswith("__") and source != module
    ]
    assert private == []


def test_the_modules_of_the_package_import_each_other_without_a_cycle():
    imports = _imports_of_the_package()
    edges = {
        module: {
            f"{source}.{name}" if f"{source}.{name}" in imports else source
            for source, name in pairs
            if source in imports or f"{source}.{name}" in imports
        }
        for module, pairs in imports.items()
    }
    state: dict[str, str] = {}

    def cycle_from(module: str, path: list[str]) -> list[str] | None:
        state[module] = "open"
        for target in sorted(edges[module] - {module}):
            if state.get(target) == "open":
                return [*path, module, target]
            if target not in state and (found := cycle_from(target, [*path, module])):
                return found
        state[module] = "done"
        return None

    cycles = [c for m in sorted(edges) if m not in state and (c := cycle_from(m, []))]
    assert cycles == []


# docs/architecture.md's layers: a package imports only packages of a lower layer (helpers of
# layer 0 are shared by all); sb3, sbx and jax never import each other.
LAYERS = {
    "perlin_rl.noise": 1,
    "perlin_rl.metrics": 2,
    "perlin_rl.policy_std": 2,
    "perlin_rl.envs": 3,
    "perlin_rl.sb3": 4,
    "perlin_rl.sbx": 4,
    "perlin_rl.jax": 4,
    "perlin_rl.figures": 4,
    "perlin_rl.zoo": 5,
    "perlin_rl.experiments": 6,
    "perlin_rl.cli": 7,
}


# docs/architecture.md's data flow of a sweep, as layers inside experiments/: what to run and
# what came of it (config, store) at the bottom, what reads them (the engines, the report), the
# sweep that drives the engines, and the demo over all of it.
EXPERIMENTS_LAYERS = {
    "perlin_rl.experiments.config": 1,
    "perlin_rl.experiments.store": 1,
    "perlin_rl.experiments.engines": 2,
    "perlin_rl.experiments.report": 2,
    "perlin_rl.experiments.sweep": 3,
    "perlin_rl.experiments.demo": 4,
}


def _layer(module: str, layers: dict[str, int] = LAYERS) -> tuple[str, int]:
    for package, layer in layers.items():
        if module == package or module.startswith(package + "."):
            return package, layer
    return "perlin_rl", 0


def test_no_package_imports_one_of_its_layer_or_above():
    wrong = []
    for module, pairs in _imports_of_the_package().items():
        package, layer = _layer(module)
        for source, _ in pairs:
            target, target_layer = _layer(source)
            if target != package and target_layer >= max(layer, 1):
                wrong.append(f"{module} imports {source}")
    assert wrong == []


def test_the_harness_imports_along_the_data_flow():
    imports = _imports_of_the_package()
    harness = [module for module in imports if module.startswith("perlin_rl.experiments.")]
    assert [m for m in harness if _layer(m, EXPERIMENTS_LAYERS)[1] == 0] == []
    wrong = []
    for module in harness:
        package, layer = _layer(module, EXPERIMENTS_LAYERS)
        for source, _ in imports[module]:
            if source == "perlin_rl.experiments":  # the names it hands on are for users
                wrong.append(f"{module} imports {source}")
            elif source.startswith("perlin_rl.experiments."):
                target, target_layer = _layer(source, EXPERIMENTS_LAYERS)
                if target != package and target_layer >= layer:
                    wrong.append(f"{module} imports {source}")
    assert wrong == []
