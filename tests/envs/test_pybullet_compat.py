import sys

import pytest

from perlin_rl.envs import pybullet_compat


def test_a_setuptools_without_pkg_resources_names_the_pip_install(monkeypatch):
    monkeypatch.setattr(pybullet_compat, "_SPECS", {})
    monkeypatch.setitem(sys.modules, "pkg_resources", None)  # import now raises ImportError
    with pytest.raises(ImportError, match=r"pip install .*'setuptools<81'"):
        pybullet_compat.bullet_specs()
