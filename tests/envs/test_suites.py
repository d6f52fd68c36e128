import re

import pytest

from perlin_rl.envs import SUITES, actions_are, get_suite, suite_of
from perlin_rl.envs.suites import Suite, resolve


def test_every_suite_is_there_with_its_ids():
    assert set(SUITES) == {
        "mountaincar",
        "mazes",
        "mujocomaze",
        "d4rlmaze",
        "dmc",
        "pybullet",
        "metaworld",
    }
    for name, ids in SUITES.items():
        assert ids and all(i.startswith(f"{name}/") for i in ids)
    assert len(SUITES["metaworld"]) == 50
    assert SUITES["pybullet"] == [
        "pybullet/HalfCheetahBulletEnv-v0",
        "pybullet/AntBulletEnv-v0",
        "pybullet/HopperBulletEnv-v0",
        "pybullet/Walker2DBulletEnv-v0",
    ]
    assert SUITES["dmc"][0] == "dmc/cartpole-swingup_sparse"
    assert "d4rlmaze/AntMaze_LargeDense-v5" in SUITES["d4rlmaze"]
    assert "mujocomaze/PointUMaze-v0" in SUITES["mujocomaze"]
    assert "mujocomaze/Ant4Rooms-v2" in SUITES["mujocomaze"]
    assert not any("Swimmer" in i or "Dense" in i for i in SUITES["mujocomaze"])
    assert len(SUITES["mujocomaze"]) == 30 + 25  # upstream's Point and Ant ids


@pytest.mark.parametrize(
    ("env_id", "suite"),
    [
        ("dmc/cheetah-run", "dmc"),
        ("dm_control/cheetah-run-v0", "dmc"),
        ("MountainCarContinuous-v0", "mountaincar"),
        ("PerlinRL/MazeRandomGoal-v0", "mazes"),
        ("PointMaze_Medium-v3", "d4rlmaze"),
        ("MujocoMaze/Point4Rooms-v1", "mujocomaze"),
        ("MujocoMaze/SwimmerUMaze-v0", "base"),
        ("PerlinRL/MazeStatic-v1", "mazes"),
        ("metaworld/push-v3", "metaworld"),
        ("pybullet/AntBulletEnv-v0", "pybullet"),
        ("Pendulum-v1", "base"),
        ("PerlinRL/ExplorationBox-v0", "base"),
    ],
)
def test_suite_of(env_id, suite):
    assert suite_of(env_id) == suite


def test_actions_are():
    assert actions_are("metaworld/reach-v3") == "velocity"
    assert actions_are("PerlinRL/ExplorationBox-v0") == "velocity"
    assert actions_are("mazes/MazeStatic-v0") == "acceleration"
    assert actions_are("mazes/MazeStatic-v1") == "velocity"
    assert actions_are("PerlinRL/MazeRandomGoal-v1") == "velocity"
    assert actions_are("mujocomaze/PointUMaze-v0") == "velocity"
    assert actions_are("MujocoMaze/PointUMazeDense-v0") == "velocity"
    assert actions_are("mujocomaze/AntUMaze-v0") == "acceleration"
    assert actions_are("MujocoMaze/SwimmerUMaze-v1") == "acceleration"
    assert actions_are("dmc/walker-run") == "acceleration"
    assert actions_are("Pendulum-v1") == "acceleration"


def test_unknown_task_or_suite_lists_the_known_ones():
    with pytest.raises(ValueError, match=r"unknown env 'dmc/cheetah-walk'.*dmc/cheetah-run"):
        suite_of("dmc/cheetah-walk")
    with pytest.raises(ValueError, match=r"unknown suite 'atari'.*mountaincar.*metaworld"):
        get_suite("atari")


def test_missing_dependency_names_the_pip_install():
    suite = Suite("x", ("t",), "base", "acceleration", ("no_such_module_xyz",), "no-such-pkg==1")
    with pytest.raises(ImportError, match="pip install no-such-pkg==1"):
        suite.check_installed()
    for name in SUITES:
        get_suite(name).check_installed()


def test_a_misspelt_task_of_a_suite_gets_a_did_you_mean():
    with pytest.raises(ValueError, match=re.escape("(did you mean dmc/cartpole-swingup_sparse")):
        resolve("dmc/cartpole-swingup_spars")
