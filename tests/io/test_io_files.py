"""Reading documents and writing files atomically."""

from __future__ import annotations

import json
import os
import stat

import pytest

from cgplus.errors import InputError
from cgplus.io import atomic_write_bytes, atomic_write_text, files


def test_atomic_write_text(tmp_path):
    f = tmp_path / "out.json"
    atomic_write_text(f, "hello\n")
    assert f.read_text() == "hello\n"
    atomic_write_text(f, "again\n")
    assert f.read_text() == "again\n"
    assert os.listdir(tmp_path) == ["out.json"]  # no temporary file left


def test_atomic_write_bytes_relative_path(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    atomic_write_bytes("b.bin", b"\x00\x01")
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01"


def test_atomic_write_keeps_old_file_on_failure(tmp_path, monkeypatch):
    f = tmp_path / "plan.json"
    f.write_text("old")

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(files.os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk full"):
        atomic_write_text(f, "new")
    assert f.read_text() == "old"
    assert os.listdir(tmp_path) == ["plan.json"]


def test_atomic_write_permissions(tmp_path):
    f = tmp_path / "new.json"
    atomic_write_text(f, "x")
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(f.stat().st_mode) == 0o666 & ~mask
    os.chmod(f, 0o600)
    atomic_write_text(f, "y")
    assert stat.S_IMODE(f.stat().st_mode) == 0o600


def test_dumps_is_indented_with_short_lists_inline():
    text = files.dumps({"pose": {"xyz": [0.0, 0, 1]}, "polygon": [[0, 0], [1, 0], [1, 1]], "ok": True, "none": None})
    assert text == (
        '{\n  "pose": {\n    "xyz": [0.0, 0, 1]\n  },\n  "polygon": [[0, 0], [1, 0], [1, 1]],\n'
        '  "ok": true,\n  "none": null\n}\n'
    )
    assert json.loads(text)["polygon"] == [[0, 0], [1, 0], [1, 1]]


def test_dumps_has_no_nan():
    assert json.loads(files.dumps({"x": float("nan"), "y": [float("inf")]})) == {"x": None, "y": [None]}


def test_read_document_yaml(tmp_path):
    f = tmp_path / "g.yml"
    f.write_text("format: cgplus-goal/1\nrelations: []\n")
    assert files.read_document(f, "cgplus-goal/1") == {"format": "cgplus-goal/1", "relations": []}


def test_read_document_checks_format(tmp_path):
    f = tmp_path / "g.json"
    f.write_text('{"format": "cgplus-goal/1"}')
    with pytest.raises(InputError, match=r"\$\.format: expected format 'cgplus-scene/1'"):
        files.read_document(f, "cgplus-scene/1")


def test_empty_yaml_is_not_an_object(tmp_path):
    f = tmp_path / "empty.yaml"
    f.write_text("")
    with pytest.raises(InputError) as info:
        files.read_document(f, "cgplus-scene/1")
    assert str(info.value) == f"{f}: $: must be a JSON object, got nothing"


def test_loader_rejects_other_argument_types():
    from cgplus.io import load_scene

    with pytest.raises(TypeError):
        load_scene(42)


def test_a_fifo_or_a_device_is_refused_without_blocking(tmp_path):
    import os

    from cgplus.errors import InputError
    from cgplus.io import load_scene

    fifo = tmp_path / "scene.json"
    os.mkfifo(fifo)  # reading it would wait for a writer forever
    for f in (fifo, "/dev/null"):
        with pytest.raises(InputError, match="not a regular file"):
            load_scene(f)
