"""What ``cgplus plan`` and ``cgplus check`` import: nothing a stacking plan does not need.

Each import here cost 20-400 ms of every command's start-up before it was
taken off the path; the test runs the commands in a fresh interpreter and
fails if one comes back.
"""

from __future__ import annotations

import json
import subprocess
import sys

from cgplus.examples import get_example
from cgplus.io.files import write_document

NOT_ON_THE_PATH = ("pydantic", "scipy", "networkx", "rich", "trimesh", "coal", "matplotlib", "pybullet", "yaml")

PROBE = """
import json, sys
from cgplus.cli import main
d = sys.argv[1]
main(["plan", f"{d}/scene.json", f"{d}/goal.json", "-o", f"{d}/plan.json"])
main(["check", f"{d}/scene.json", "--goal", f"{d}/goal.json", "--plan", f"{d}/plan.json"])
print(json.dumps(sorted(sys.modules)))
"""


def test_plan_and_check_of_a_stack_import_no_heavy_package(tmp_path):
    scene, goal = get_example("stacking", n=4, seed=0)
    write_document(tmp_path / "scene.json", scene)
    write_document(tmp_path / "goal.json", goal)
    out = subprocess.run([sys.executable, "-c", PROBE, str(tmp_path)], capture_output=True, text=True, check=True)
    modules = json.loads(out.stdout.strip().splitlines()[-1])
    tops = {m.split(".")[0] for m in modules}
    assert not tops & set(NOT_ON_THE_PATH), sorted(tops & set(NOT_ON_THE_PATH))
    assert not [m for m in modules if m.startswith(("cgplus.motion", "cgplus.sim", "cgplus.viz"))]
    assert json.loads((tmp_path / "plan.json").read_text())["status"] == "solved"
