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

import os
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


def cabinet_urdf(path: str | os.PathLike, *, drawer_limit: float = 0.4, door_limit: float = -1.57) -> Path:
    """Write the cabinet to ``path`` and return it; the door (hinged on its left edge) opens outwards by
    ``door_limit`` rad."""
    path = Path(path)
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


# -- assets written the way the libraries write them (issue 22) ------------------------------
#
# PartNet-Mobility / SAPIEN: an empty ``base`` link, the body under it by a
# fixed joint turned ``rpy="pi/2 0 -pi/2"`` (the files are y-up), every
# moving link's collision origin the opposite of its joint's, meshes as OBJ
# files, ``semantics.txt`` beside. Each variant holds one convention the
# importer must survive.

_RB = None


def _body_rotation():
    """The rotation of PartNet-Mobility's base -> body joint (rpy pi/2, 0, -pi/2)."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_euler("xyz", [1.5707963267948966, 0.0, -1.5707963267948966]).as_matrix()


def _slab(size, centre):
    import trimesh

    b = trimesh.creation.box(size)
    b.apply_translation(centre)
    return b


def _write_obj(path: Path, meshes, R, union: bool = False) -> None:
    """Write ``meshes`` (z-up asset frame) into ``path`` in the body frame (rotation ``R``), as PartNet-Mobility
    does: a moving link's collision origin takes it back to its joint's frame."""
    import numpy as np
    import trimesh

    m = (
        trimesh.boolean.union(meshes, engine="manifold")
        if union and len(meshes) > 1
        else trimesh.util.concatenate(meshes)
    )
    v = np.asarray(m.vertices) @ R  # asset -> body frame: R^T v, row-wise
    trimesh.Trimesh(v, m.faces, process=False).export(str(path))


def _fmt(v) -> str:
    return " ".join(f"{float(x):.6f}" for x in v)


def partnet_cabinet(folder: Path, *, variant: str = "door+drawer") -> Path:
    """A PartNet-Mobility-style cabinet in ``folder`` (``mobility.urdf``, ``textured_objs/*.obj``, ``semantics.txt``).

    The carcass (0.5 deep, 0.6 wide, 0.7 tall, front at +x) is one concave
    mesh, its boards fused. ``variant``:

    - ``"door+drawer"``: a hinged door over the upper bay with a glass pane
      of two triangles and a knob (a revolute joint on the door), a drawer
      (one concave mesh) below, a button (a short prismatic joint) on top;
    - ``"sliding"``: two sliding doors (prismatic, along y) over the whole front;
    - ``"chain"``: the carcass's boards each a link under an empty frame link
      by fixed joints, a door hinged on that empty link (z-up, no turned base).
    """
    import numpy as np

    folder.mkdir(parents=True, exist_ok=True)
    objs = folder / "textured_objs"
    objs.mkdir(exist_ok=True)
    yup = variant != "chain"
    R = _body_rotation() if yup else np.eye(3)
    D, Wd, H, t = 0.5, 0.6, 0.7, 0.02
    boards = {
        "bottom": ((D, Wd, t), (0, 0, t / 2)),
        "top": ((D, Wd, t), (0, 0, H - t / 2)),
        "left": ((D, t, H - 2 * t), (0, -Wd / 2 + t / 2, H / 2)),
        "right": ((D, t, H - 2 * t), (0, Wd / 2 - t / 2, H / 2)),
        "back": ((t, Wd - 2 * t, H - 2 * t), (-D / 2 + t / 2, 0, H / 2)),
    }
    if variant == "door+drawer":
        boards["shelf"] = ((D - t, Wd - 2 * t, t), (t / 2, 0, 0.3))

    def frame_of(v):  # a vector of the asset frame in the body frame
        return R.T @ np.asarray(v, float)

    links, joints, sem = [], [], []

    def link(name, files, offset=(0, 0, 0)):
        col = "".join(
            f'<collision><origin xyz="{_fmt(frame_of(-np.asarray(offset)))}"/><geometry>'
            f'<mesh filename="textured_objs/{f}"/></geometry></collision>'
            for f in files
        )
        links.append(f'<link name="{name}">{col}</link>')

    def joint(name, kind, parent, child, xyz, axis, lo, hi):
        lim = f'<limit lower="{lo}" upper="{hi}"/>' if lo is not None else ""
        joints.append(
            f'<joint name="{name}" type="{kind}"><origin xyz="{_fmt(frame_of(xyz))}"/>'
            f'<axis xyz="{_fmt(frame_of(axis))}"/><parent link="{parent}"/><child link="{child}"/>{lim}</joint>'
        )

    if variant == "chain":
        links.append('<link name="frame"/>')
        joints.append('<joint name="to_frame" type="fixed"><parent link="base"/><child link="frame"/></joint>')
        for k, (name, (size, c)) in enumerate(boards.items()):
            _write_obj(objs / f"original-{k}.obj", [_slab(size, c)], R)
            link(f"wall_{name}", [f"original-{k}.obj"])
            joints.append(
                f'<joint name="fix_{name}" type="fixed"><parent link="frame"/><child link="wall_{name}"/></joint>'
            )
        body = "frame"
    else:
        _write_obj(objs / "original-1.obj", [_slab(s, c) for s, c in boards.values()], R, union=True)
        link("link_0", ["original-1.obj"])
        joints.append(
            '<joint name="joint_0" type="fixed"><origin rpy="1.570796326794897 0 -1.570796326794897" xyz="0 0 0"/>'
            '<parent link="base"/><child link="link_0"/></joint>'
        )
        sem.append("link_0 heavy cabinet_body")
        body = "link_0"
    front = D / 2
    if variant in ("door+drawer", "chain"):
        top = (0.3 + t / 2) if variant == "door+drawer" else t
        hinge = np.array([front + 0.011, -Wd / 2, (top + H - t) / 2 if variant == "door+drawer" else H / 2])
        door_h = (H - t - top) - 0.004
        frame_parts = [
            _slab((0.02, 0.05, door_h), (front + 0.011, -Wd / 2 + 0.025, hinge[2])),
            _slab((0.02, 0.05, door_h), (front + 0.011, Wd / 2 - 0.025, hinge[2])),
            _slab((0.02, Wd - 0.1, 0.05), (front + 0.011, 0, hinge[2] + door_h / 2 - 0.025)),
            _slab((0.02, Wd - 0.1, 0.05), (front + 0.011, 0, hinge[2] - door_h / 2 + 0.025)),
        ]
        _write_obj(objs / "original-12.obj", frame_parts, R)
        files = ["original-12.obj"]
        if variant == "door+drawer":  # the glass: two triangles in the door's plane
            y0, y1, z0, z1 = -Wd / 2 + 0.05, Wd / 2 - 0.05, hinge[2] - door_h / 2 + 0.05, hinge[2] + door_h / 2 - 0.05
            x = front + 0.011
            quad = np.array([[x, y0, z0], [x, y1, z0], [x, y1, z1], [x, y0, z1]])
            with open(objs / "original-13.obj", "w", encoding="utf-8") as fh:
                for p in quad @ R:
                    fh.write(f"v {_fmt(p)}\n")
                fh.write("f 1 2 3\nf 1 3 4\n")
            files.append("original-13.obj")
        link("link_1", files, hinge)
        joint("joint_1", "revolute", body, "link_1", hinge, (0, 0, 1), -1.57, 0.0)
        sem.append("link_1 hinge door")
        if variant == "door+drawer":  # a knob on the door, and a button on the carcass's top
            knob = hinge + np.array([0.03, Wd - 0.08, 0.0])
            _write_obj(objs / "original-14.obj", [_slab((0.03, 0.02, 0.02), knob)], R)
            link("link_2", ["original-14.obj"], knob)
            joint("joint_2", "revolute", "link_1", "link_2", knob - hinge, (1, 0, 0), -0.5, 0.5)
            sem.append("link_2 hinge knob")
            button = np.array([0.1, 0.2, H + 0.006])
            _write_obj(objs / "original-15.obj", [_slab((0.03, 0.03, 0.01), button)], R)
            link("link_3", ["original-15.obj"], button)
            joint("joint_3", "prismatic", body, "link_3", button, (0, 0, -1), 0.0, 0.004)
            sem.append("link_3 slider button")
            # the drawer: one concave mesh (an open box), sliding out along +x
            dz, dh = t + 0.002, 0.3 - t / 2 - t - 0.006
            dc = np.array([0.0, 0.0, dz])
            dparts = [
                _slab((D - t - 0.004, Wd - 2 * t - 0.006, 0.01), (0.0, 0, dz + 0.005)),
                _slab((0.02, Wd - 2 * t - 0.006, dh), (front - t + 0.012, 0, dz + dh / 2)),
                _slab((0.02, Wd - 2 * t - 0.006, dh), (-D / 2 + t + 0.012, 0, dz + dh / 2)),
                _slab((D - t - 0.004, 0.02, dh), (0.0, -Wd / 2 + t + 0.013, dz + dh / 2)),
                _slab((D - t - 0.004, 0.02, dh), (0.0, Wd / 2 - t - 0.013, dz + dh / 2)),
            ]
            _write_obj(objs / "original-16.obj", dparts, R, union=True)
            link("link_4", ["original-16.obj"], dc)
            joint("joint_4", "prismatic", body, "link_4", dc, (1, 0, 0), 0.0, 0.35)
            sem.append("link_4 slider drawer")
    elif variant == "sliding":
        for k, (y, x) in enumerate(((-Wd / 4, front + 0.011), (Wd / 4, front + 0.033))):
            c = np.array([x, y, H / 2])
            _write_obj(objs / f"original-{7 + k}.obj", [_slab((0.02, Wd / 2 - 0.004, H - 0.004), c)], R)
            link(f"link_{1 + k}", [f"original-{7 + k}.obj"], c)
            joint(f"joint_{1 + k}", "prismatic", body, f"link_{1 + k}", c, (0, 1 if k == 0 else -1, 0), 0.0, 0.28)
            sem.append(f"link_{1 + k} slider door")
    text = '<?xml version=\'1.0\'?>\n<robot name="partnet_test">\n<link name="base"/>\n'
    text += "\n".join(links + joints) + "\n</robot>\n"
    (folder / "mobility.urdf").write_text(text, encoding="utf-8")
    (folder / "semantics.txt").write_text("\n".join(sem) + "\n", encoding="utf-8")
    (folder / "meta.json").write_text('{"model_cat": "StorageFurniture"}', encoding="utf-8")
    return folder / "mobility.urdf"
