"""The rules' tolerances are read from cgplus.tolerances.TOL, not written out again in the modules."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "cgplus"
WRITTEN_OUT = {
    "1 degree": re.compile(r"radians\(\s*1(\.0*)?\s*\)|deg2rad\(\s*1(\.0*)?\s*\)"),
    "cos 1 degree": re.compile(r"0\.99984\d*"),
}


@pytest.mark.parametrize("path", sorted(p.relative_to(SRC) for p in SRC.rglob("*.py") if p.name != "tolerances.py"))
def test_no_module_writes_the_angle_tolerance_itself(path):
    text = (SRC / path).read_text(encoding="utf-8")
    found = [what for what, pattern in WRITTEN_OUT.items() if pattern.search(text)]
    assert not found, f"{path}: writes {found} out; use TOL.angle / TOL.cos_angle"
