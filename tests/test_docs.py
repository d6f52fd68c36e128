"""The documentation site builds with warnings as errors, covers the API, and its code runs."""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm

import perlin_rl

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"\]\(([^)\s]+)\)")
FENCE = re.compile(r"^```python\n(.*?)^```", re.M | re.S)
SNIPPET_STEPS = 64


def subpackages() -> list[str]:
    return sorted(m.name for m in pkgutil.iter_modules(perlin_rl.__path__) if m.ispkg)


def public_names(package: str) -> Iterator[str]:
    """Yield the dotted names the reference must show: the package's __all__ and every
    class and function each of its modules defines (not starting with an underscore)."""
    module = importlib.import_module(f"perlin_rl.{package}")
    for name in getattr(module, "__all__", []):
        yield f"perlin_rl.{package}.{name}"
    for info in pkgutil.walk_packages(module.__path__, f"perlin_rl.{package}."):
        sub = importlib.import_module(info.name)
        for name, obj in vars(sub).items():
            defined_here = getattr(obj, "__module__", None) == info.name
            if (
                not name.startswith("_")
                and defined_here
                and inspect.isclass(obj) | inspect.isfunction(obj)
            ):
                yield f"{info.name}.{name}"


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("site")
    result = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    return out


def test_every_subpackage_has_a_reference_page() -> None:
    pages = {p.stem for p in (ROOT / "docs" / "api").glob("*.md")}
    assert set(subpackages()) <= pages
    nav = (ROOT / "mkdocs.yml").read_text()
    for package in subpackages():
        assert f"api/{package}.md" in nav
        text = (ROOT / "docs" / "api" / f"{package}.md").read_text()
        assert f"::: perlin_rl.{package}\n" in text


@pytest.mark.parametrize("package", subpackages())
def test_reference_shows_every_public_name(site: Path, package: str) -> None:
    html = (site / "api" / package / "index.html").read_text()
    anchors = set(re.findall(r'id="(perlin_rl\.[^"]+)"', html))
    # A name the package exports lazily (metrics' statistics) shows under its own module.
    shown = anchors | {f"perlin_rl.{package}.{anchor.rsplit('.', 1)[1]}" for anchor in anchors}
    missing = [name for name in public_names(package) if name not in shown]
    assert not missing


def test_site_holds_every_page_and_example(site: Path) -> None:
    for page in (ROOT / "docs").glob("*.md"):
        name = "" if page.stem == "index" else page.stem
        assert (site / name / "index.html").exists(), page.name
    examples = (site / "examples" / "index.html").read_text()
    for script in (ROOT / "examples").glob("*.py"):
        first_line = script.read_text().splitlines()[0].strip('"')
        assert first_line.split(":")[0] in examples, script.name


def test_relative_links_resolve_in_the_repository() -> None:
    # The site's own check cannot see files outside docs/ (experiments/*.yaml), GitHub can.
    broken = []
    for page in PAGES:
        for target in LINK.findall(page.read_text()):
            if re.match(r"[a-z]+:|#", target):
                continue
            path = (page.parent / target.split("#")[0]).resolve()
            if not path.exists():
                broken.append(f"{page.name}: {target}")
    assert not broken


class StopAfter(BaseCallback):
    """Stops learn after a few steps: the snippets show calls, not a training budget."""

    def _on_step(self) -> bool:
        return self.num_timesteps < SNIPPET_STEPS


def short_learn(learn: Callable[..., Any]) -> Callable[..., Any]:
    def wrapped(self: Any, total_timesteps: int, callback: Any = None, **kwargs: Any) -> Any:
        extra = [] if callback is None else callback if isinstance(callback, list) else [callback]
        return learn(self, total_timesteps, callback=[*extra, StopAfter()], **kwargs)

    return wrapped


def snippets(page: Path) -> list[str]:
    # A block that only includes an example (`--8<--`) is run by tests/test_examples.py.
    return [b for b in FENCE.findall(page.read_text()) if not b.startswith("--8<--")]


def test_the_guides_have_snippets() -> None:
    assert {"README.md", "sb3.md", "noise.md"} <= {p.name for p in PAGES if snippets(p)}


@pytest.mark.slow
@pytest.mark.parametrize("page", [p for p in PAGES if snippets(p)], ids=lambda p: p.name)
def test_python_snippets_run(page: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    blocks = snippets(page)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "experiments").symlink_to(ROOT / "experiments")
    for cls in (OnPolicyAlgorithm, OffPolicyAlgorithm):
        monkeypatch.setattr(cls, "learn", short_learn(cls.learn))
    namespace: dict[str, Any] = {"__name__": "__snippet__"}
    for block in blocks:  # one namespace per page, in order, as a reader runs them
        if "perlin_rl.jax.ppo" in block:
            run_in_fresh_interpreter(block, page, tmp_path)
        else:
            exec(compile(block, f"{page.name} snippet", "exec"), namespace)


# A JAX training snippet runs as a reader runs it, in an interpreter of its own, on 2 seeds and a
# budget of 2048 steps (up to whole evaluation periods; as the SB3 snippets' learn is cut short),
# with a bound that turns a hang into a failure: XLA's CPU runtime once hung in these programs
# (LAPACK's batched QR in the network init, docs/jax.md).
JAX_SNIPPET_TIMEOUT = 600
JAX_SNIPPET_BUDGET = {
    re.compile(r"seeds=range\(\d+\)"): "seeds=range(2)",
    re.compile(r"\b(timesteps|eval_every)=[\d_]+"): r"\1=2048",
}


def run_in_fresh_interpreter(block: str, page: Path, cwd: Path) -> None:
    for pattern, budget in JAX_SNIPPET_BUDGET.items():
        block = pattern.sub(budget, block)
    try:
        done = subprocess.run(
            [sys.executable, "-c", block],
            cwd=cwd,
            capture_output=True,
            text=True,
            timeout=JAX_SNIPPET_TIMEOUT,
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"{page.name}: a JAX snippet ran over {JAX_SNIPPET_TIMEOUT} s")
    assert done.returncode == 0, f"{page.name} snippet failed:\n{done.stderr[-3000:]}"
