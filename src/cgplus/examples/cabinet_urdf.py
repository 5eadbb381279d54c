"""A cabinet as a URDF: a carcass with a shelf, a door on the upper bay, a drawer below.

For ``cgplus import-urdf`` (its tests, and a user trying it): the door is a
``revolute`` joint hinged on its left edge, the drawer a ``prismatic`` one;
every part is a box.

>>> import tempfile, pathlib
>>> path = cabinet_urdf(pathlib.Path(tempfile.mkdtemp()) / "cabinet.urdf")
>>> path.read_text().count("<joint ")
2
"""

from __future__ import annotations

from pathlib import Path

CARCASS = [  # (name, size, xyz) in the carcass frame: 0.6 deep (front at x = +0.3), 0.8 wide, 0.8 tall
    ("bottom", (0.6, 0.8, 0.02), (0.0, 0.0, 0.01)),
    ("top", (0.6, 0.8, 0.02), (0.0, 0.0, 0.79)),
    ("left", (0.6, 0.02, 0.76), (0.0, -0.39, 0.4)),
    ("right", (0.6, 0.02, 0.76), (0.0, 0.39, 0.4)),
    ("back", (0.02, 0.76, 0.76), (-0.29, 0.0, 0.4)),
    ("shelf", (0.58, 0.76, 0.02), (0.01, 0.0, 0.4)),
]
DRAWER = [  # in the drawer frame, which sits at (0.025, 0, 0.022): its bottom 2 mm above the carcass's
    ("d_bottom", (0.55, 0.72, 0.01), (0.0, 0.0, 0.005)),
    ("d_front", (0.02, 0.72, 0.28), (0.265, 0.0, 0.14)),
    ("d_back", (0.02, 0.72, 0.2), (-0.265, 0.0, 0.1)),
    ("d_left", (0.51, 0.02, 0.2), (0.0, -0.35, 0.1)),
    ("d_right", (0.51, 0.02, 0.2), (0.0, 0.35, 0.1)),
]


def _collisions(parts) -> str:
    return "".join(
        f'<collision name="{n}"><origin xyz="{x} {y} {z}"/><geometry><box size="{a} {b} {c}"/></geometry></collision>'
        for n, (a, b, c), (x, y, z) in parts
    )


def cabinet_urdf(path: Path, *, drawer_limit: float = 0.4, door_limit: float = -1.57) -> Path:
    """Write the cabinet; the door (hinged on its left edge) opens outwards by ``door_limit`` rad."""
    inertial = (
        '<inertial><mass value="{m}"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>'
    )
    text = f"""<?xml version="1.0"?>
<robot name="test_cabinet">
  <link name="cabinet">{inertial.format(m=20)}{_collisions(CARCASS)}</link>
  <link name="door">{inertial.format(m=2)}
    <collision><origin xyz="0 0.39 0"/><geometry><box size="0.02 0.78 0.38"/></geometry></collision></link>
  <link name="drawer">{inertial.format(m=2)}{_collisions(DRAWER)}</link>
  <joint name="door_hinge" type="revolute"><parent link="cabinet"/><child link="door"/>
    <origin xyz="0.31 -0.39 0.595"/><axis xyz="0 0 1"/>
    <limit lower="{min(door_limit, 0)}" upper="{max(door_limit, 0)}" effort="10" velocity="1"/></joint>
  <joint name="drawer_slide" type="prismatic"><parent link="cabinet"/><child link="drawer"/>
    <origin xyz="0.025 0 0.022"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="{drawer_limit}" effort="10" velocity="1"/></joint>
</robot>
"""
    path.write_text(text, encoding="utf-8")
    return path
