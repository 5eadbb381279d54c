"""``cgplus import-urdf``: exit statuses, the written scene, bad input."""

from __future__ import annotations

from pathlib import Path

import pytest
from cli_support import assert_bad_input, read_json, run

pybullet_data = pytest.importorskip("pybullet_data")
pytest.importorskip("yourdfpy")
DATA = Path(pybullet_data.getDataPath())


def test_import_a_shipped_object_then_check_it(capsys, tmp_path):
    out = tmp_path / "mug.json"
    r = run(capsys, "import-urdf", DATA / "objects/mug.urdf", "-o", out)
    assert r.rc == 0, (r.out, r.err)
    assert "base_link: movable, on scene:ground" in r.out and f"written to {out}" in r.out
    assert read_json(out)["objects"][0]["geometry"][0]["type"] == "mesh"
    assert run(capsys, "check", out).rc == 0


def test_fixture_and_movable_override_the_root(capsys, tmp_path):
    out = tmp_path / "a.json"
    assert run(capsys, "import-urdf", DATA / "cube_small.urdf", "-o", out, "--fixture").rc == 0
    assert read_json(out)["objects"][0]["movable"] is False
    assert run(capsys, "import-urdf", DATA / "tray/traybox.urdf", "-o", out, "--movable").rc == 0
    assert read_json(out)["objects"][0]["movable"] is True
    r = run(capsys, "import-urdf", DATA / "cube_small.urdf", "-o", out, "--fixture", "--movable")
    assert r.rc == 2


def test_frozen_joints_are_reported_as_notes(capsys, tmp_path):
    r = run(capsys, "import-urdf", DATA / "r2d2.urdf", "-o", tmp_path / "r2d2.json")
    assert r.rc == 0, (r.out, r.err)
    assert "note: joint head_swivel (continuous) frozen at 0" in r.out


@pytest.mark.parametrize(
    ("text", "where"),
    [
        ("<robot name='r'><link name='a'/></robot>", "/robot"),
        ("not xml", "/robot"),
        (
            "<robot name='r'><link name='a'><collision><geometry><mesh filename='gone.stl'/></geometry></collision></link></robot>",
            "/robot/link[@name='a']/collision[0]/geometry/mesh/@filename",
        ),
    ],
)
def test_bad_urdf_exits_2_with_one_line(capsys, tmp_path, text, where):
    f = tmp_path / "bad.urdf"
    f.write_text(text, encoding="utf-8")
    assert_bad_input(run(capsys, "import-urdf", f, "-o", tmp_path / "o.json"), f, where)
    assert not (tmp_path / "o.json").exists()


def test_missing_urdf_exits_2(capsys, tmp_path):
    assert_bad_input(
        run(capsys, "import-urdf", tmp_path / "none.urdf", "-o", tmp_path / "o.json"), "none.urdf", "/robot"
    )


def test_import_a_generated_cabinet_with_snap_keeps_its_joints(capsys, tmp_path):
    from cgplus.examples.cabinet_urdf import cabinet_urdf
    from cgplus.io import load_scene

    urdf = cabinet_urdf(tmp_path / "cabinet.urdf")
    out = tmp_path / "cabinet.json"
    r = run(capsys, "import-urdf", urdf, "-o", out, "--snap", "2mm")
    assert r.rc == 0, (r.out, r.err)
    assert "drawer: fixture, on cabinet:drawer_bay" in r.out
    doc = read_json(out)
    assert {o["id"]: o["joint"]["type"] for o in doc["objects"]} == {"cabinet": "revolute", "drawer": "prismatic"}
    assert run(capsys, "check", out).rc == 0
    assert load_scene(out).nodes["drawer"].joint is not None


def test_without_yourdfpy_the_extra_is_named(capsys, tmp_path, monkeypatch):
    import sys

    for name in [m for m in sys.modules if m == "yourdfpy" or m.startswith("yourdfpy.")]:
        monkeypatch.setitem(sys.modules, name, None)
    monkeypatch.setitem(sys.modules, "yourdfpy", None)
    r = run(capsys, "import-urdf", DATA / "cube_small.urdf", "-o", tmp_path / "o.json")
    assert r.rc == 2 and len(r.err_lines) == 1 and "cgplus[motion]" in r.err, r.err
    assert not (tmp_path / "o.json").exists()
