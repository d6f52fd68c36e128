"""The three agents of mujoco-maze 0.2.0 (Point, Ant, Swimmer): their MJCF and constants.

The MJCF is built here (no asset files) with upstream's physical values; only looks (textures,
materials) are left out. Stepping lives in :mod:`.env`, the Point's kinematics in :mod:`.point`.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Literal

ActionKind = Literal["velocity", "acceleration"]


@dataclass(frozen=True)
class AgentSpec:
    """What the maze needs to know of an agent.

    :param name: ``"Point"``, ``"Ant"`` or ``"Swimmer"``.
    :param frame_skip: physics steps per env step.
    :param manual_collision: walls are enforced by :mod:`.collision` (Point), not contacts.
    :param radius: the collision radius of the manual collision.
    :param n_qpos: how many qpos entries belong to the agent (observed and reset with noise);
        None: all of them, the maze's blocks and balls too (upstream's Swimmer).
    :param n_qvel: the same for qvel.
    :param actions_are: what the action sets, for the mean squared jerk.
    """

    name: str
    frame_skip: int
    manual_collision: bool
    radius: float | None
    n_qpos: int | None
    n_qvel: int | None
    actions_are: ActionKind


POINT = AgentSpec("Point", 1, True, 0.4, 3, 3, "velocity")
"""A kinematic unicycle: action (forward step, heading increment) in [-1, 1] x [-0.25, 0.25]."""
ANT = AgentSpec("Ant", 5, False, None, 15, 14, "acceleration")
"""Gym's four-legged ant, eight joint torques in [-30, 30]."""
SWIMMER = AgentSpec("Swimmer", 4, False, None, None, None, "acceleration")
"""Gym's three-link swimmer in a viscous fluid, two joint torques in [-1, 1]."""

AGENT_SPECS = {a.name: a for a in (POINT, ANT, SWIMMER)}
"""Every agent by name."""

HOST_AGENTS = tuple(a.name for a in AGENT_SPECS.values() if a.n_qpos is not None)
"""The agents whose mazes step on the host for the JAX engine (`batch.MazeEnvBatch`): Point and
Ant. The Swimmer's reset noises its whole state, blocks included, which the JAX reset does not
draw."""

POINT_VELOCITY_LIMIT = 10.0
"""Upstream clips every qvel entry to this before each Point step."""


def _sub(parent: ET.Element, tag: str, **attrib: str) -> ET.Element:
    return ET.SubElement(parent, tag, {k.rstrip("_"): v for k, v in attrib.items()})


def _skeleton(option: dict[str, str], joint: dict[str, str], geom: dict[str, str]) -> ET.Element:
    root = ET.Element("mujoco")
    # autolimits="false": joint limits only where "limited" says so, as MuJoCo 2 read them
    # (MuJoCo 3's inference rejects upstream's object-ball joints).
    _sub(root, "compiler", inertiafromgeom="true", angle="degree", autolimits="false")
    _sub(root, "option", **option)
    default = _sub(root, "default")
    _sub(default, "joint", **joint)
    _sub(default, "geom", **geom)
    world = _sub(root, "worldbody")
    _sub(world, "light", directional="true", diffuse="1 1 1", pos="0 0 30", dir="0 0 -1")
    return root


def point_xml() -> ET.Element:
    """Upstream's point.xml: a sphere of radius 0.5 with an arrow, slide x, slide y, hinge z."""
    root = _skeleton(
        {"timestep": "0.02", "integrator": "RK4"},
        {"limited": "false", "armature": "0", "damping": "0"},
        {
            "condim": "3",
            "conaffinity": "0",
            "margin": "0",
            "friction": "1.0 0.5 0.5",
            "rgba": "0.8 0.6 0.4 1",
            "density": "100",
        },
    )
    world = root.find("worldbody")
    _floor(world, pos="0 0 0", size="40 40 40")
    torso = _sub(world, "body", name="torso", pos="0 0 0")
    # solimp as upstream (stiffer than rllab's) so the sphere does not sink into the walls.
    solid = {"rgba": "0.8 0.4 0.1 1", "solimp": "0.9 0.99 0.001"}
    _sub(torso, "geom", name="pointbody", type_="sphere", size="0.5", pos="0 0 0.5", **solid)
    _sub(
        torso, "geom", name="pointarrow", type_="box", size="0.5 0.1 0.1", pos="0.6 0 0.5", **solid
    )
    _sub(torso, "joint", name="ballx", type_="slide", axis="1 0 0", pos="0 0 0")
    _sub(torso, "joint", name="bally", type_="slide", axis="0 1 0", pos="0 0 0")
    _sub(torso, "joint", name="rot", type_="hinge", axis="0 0 1", pos="0 0 0", limited="false")
    actuator = _sub(root, "actuator")
    # Dummy motors: the Point sets qpos itself; they only give the action box.
    _sub(actuator, "motor", joint="ballx", ctrlrange="-1 1", ctrllimited="true")
    _sub(actuator, "motor", joint="rot", ctrlrange="-0.25 0.25", ctrllimited="true")
    return root


def _floor(world: ET.Element, pos: str, size: str) -> None:
    _sub(
        world, "geom", name="floor", pos=pos, size=size, type_="plane", conaffinity="1",
        rgba="0.8 0.9 0.8 1", condim="3",
    )  # fmt: skip


# Legs of the ant in upstream's order: (body, direction (x, y), ankle axis, ankle range).
_ANT_LEGS = (
    ("front_left_leg", (1, 1), "-1 1 0", "30 70"),
    ("front_right_leg", (-1, 1), "1 1 0", "-70 -30"),
    ("back_leg", (-1, -1), "-1 1 0", "-70 -30"),
    ("right_back_leg", (1, -1), "1 1 0", "30 70"),
)
_ANT_GEOMS = (  # (thigh, shin) geom names per leg
    ("left_leg_geom", "left_ankle_geom"),
    ("right_leg_geom", "right_ankle_geom"),
    ("back_leg_geom", "third_ankle_geom"),
    ("rightback_leg_geom", "fourth_ankle_geom"),
)


def ant_xml() -> ET.Element:
    """Upstream's ant.xml (gym's ant): a sphere torso on a free joint, four two-joint legs."""
    root = _skeleton(
        {"timestep": "0.02", "integrator": "RK4"},
        {"limited": "true", "armature": "1", "damping": "1"},
        {
            "condim": "3",
            "conaffinity": "0",
            "margin": "0.01",
            "friction": "1 0.5 0.5",
            "solref": ".02 1",
            "solimp": ".8 .8 .01",
            "rgba": "0.8 0.6 0.4 1",
            "density": "5.0",
        },
    )
    world = root.find("worldbody")
    _floor(world, pos="0 0 0", size="40 40 40")
    torso = _sub(world, "body", name="torso", pos="0 0 0.75")
    _sub(torso, "geom", name="torso_geom", type_="sphere", size="0.25", pos="0 0 0")
    _sub(
        torso, "joint", name="root", type_="free", limited="false", pos="0 0 0", axis="0 0 1",
        margin="0.01", armature="0", damping="0",
    )  # fmt: skip
    for k, ((body, (sx, sy), axis, ankle_range), (thigh, shin)) in enumerate(
        zip(_ANT_LEGS, _ANT_GEOMS, strict=True), start=1
    ):
        leg = _sub(torso, "body", name=body, pos="0 0 0")
        hip_at = f"{0.2 * sx} {0.2 * sy} 0.0"
        _sub(leg, "geom", name=f"aux_{k}_geom", type_="capsule", size="0.08",
             fromto=f"0.0 0.0 0.0 {hip_at}")  # fmt: skip
        aux = _sub(leg, "body", name=f"aux_{k}", pos=f"{0.2 * sx} {0.2 * sy} 0")
        _sub(aux, "joint", name=f"hip_{k}", type_="hinge", pos="0.0 0.0 0.0", axis="0 0 1",
             range="-30 30")  # fmt: skip
        _sub(aux, "geom", name=thigh, type_="capsule", size="0.08", fromto=f"0.0 0.0 0.0 {hip_at}")
        foot = _sub(aux, "body", pos=f"{0.2 * sx} {0.2 * sy} 0")
        _sub(foot, "joint", name=f"ankle_{k}", type_="hinge", pos="0.0 0.0 0.0", axis=axis,
             range=ankle_range)  # fmt: skip
        _sub(foot, "geom", name=shin, type_="capsule", size="0.08",
             fromto=f"0.0 0.0 0.0 {0.4 * sx} {0.4 * sy} 0.0")  # fmt: skip
    actuator = _sub(root, "actuator")
    for k in (4, 1, 2, 3):  # upstream's actuator order
        for part in ("hip", "ankle"):
            _sub(actuator, "motor", joint=f"{part}_{k}", ctrlrange="-30.0 30.0", ctrllimited="true")
    return root


def swimmer_xml() -> ET.Element:
    """Upstream's swimmer.xml (gym's swimmer), with one change so that it compiles on MuJoCo 3.

    Upstream's ``<option collision="predefined">`` (MuJoCo <= 2.1: collide only explicit
    ``<pair>``s, of which there are none) no longer exists; ``<flag contact="disable"/>`` is
    the same physics: the swimmer touches neither floor nor walls, exactly as upstream's did.
    (Upstream's light position ``"0 0s 1.3"``, a typo MuJoCo 3 also refuses, is ours to write.)
    """
    root = _skeleton(
        {"density": "4000", "integrator": "RK4", "timestep": "0.01", "viscosity": "0.1"},
        {"armature": "0.1"},
        {"conaffinity": "1", "condim": "1", "contype": "1", "rgba": "0.8 0.6 .4 1"},
    )
    _sub(root.find("option"), "flag", contact="disable")
    world = root.find("worldbody")
    _floor(world, pos="0 0 -0.1", size="40 40 0.1")
    torso = _sub(world, "body", name="torso", pos="0 0 0")
    _sub(torso, "geom", name="frontbody", density="1000", fromto="1.5 0 0 0.5 0 0", size="0.1",
         type_="capsule")  # fmt: skip
    _sub(torso, "joint", axis="1 0 0", name="slider1", pos="0 0 0", type_="slide")
    _sub(torso, "joint", axis="0 1 0", name="slider2", pos="0 0 0", type_="slide")
    _sub(torso, "joint", axis="0 0 1", name="rot", pos="0 0 0", type_="hinge")
    mid = _sub(torso, "body", name="mid", pos="0.5 0 0")
    _sub(mid, "geom", name="midbody", density="1000", fromto="0 0 0 -1 0 0", size="0.1",
         type_="capsule")  # fmt: skip
    _sub(mid, "joint", axis="0 0 1", limited="true", name="rot2", pos="0 0 0", range="-100 100",
         type_="hinge")  # fmt: skip
    back = _sub(mid, "body", name="back", pos="-1 0 0")
    _sub(back, "geom", name="backbody", density="1000", fromto="0 0 0 -1 0 0", size="0.1",
         type_="capsule")  # fmt: skip
    _sub(back, "joint", axis="0 0 1", limited="true", name="rot3", pos="0 0 0", range="-100 100",
         type_="hinge")  # fmt: skip
    actuator = _sub(root, "actuator")
    for joint in ("rot2", "rot3"):
        _sub(actuator, "motor", ctrllimited="true", ctrlrange="-1 1", gear="150.0", joint=joint)
    return root


AGENT_XML = {"Point": point_xml, "Ant": ant_xml, "Swimmer": swimmer_xml}
"""The MJCF builder of each agent."""
