"""How the commands read their files: the scene (snapped with ``--snap``), a document's format."""

from __future__ import annotations

from .output import out
from .process import load_frozen


def load_snapped(path: str, tol: float | None, deadline=None):
    """Load a scene, snapped when ``--snap`` was given; prints each correction."""
    from ..io import load_scene

    scene = load_frozen(load_scene, path, deadline=deadline)
    if tol is None:
        return scene, None
    from ..graph.snap import snap_scene

    report = snap_scene(scene, tol)
    for line in report.lines():
        out(f"snap: {line}")
    return report.scene, report


def doc_format(path: str) -> str:
    from ..io.files import read_document

    return str(read_document(path).get("format", ""))
