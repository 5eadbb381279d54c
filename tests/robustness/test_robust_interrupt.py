"""Ctrl-C during ``cgplus plan``: exit 130, one clear line, no traceback, the output file untouched."""

from __future__ import annotations

import json
import os
import pty
import select
import signal
import subprocess
import sys
import time

import pytest

from cgplus.examples import get_example

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals and pseudo-terminals")


def _read_available(fd: int, timeout: float) -> bytes:
    out = b""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        ready, _, _ = select.select([fd], [], [], 0.05)
        if not ready:
            if out:
                break
            continue
        try:
            chunk = os.read(fd, 65536)
        except OSError:  # the other end closed
            break
        if not chunk:
            break
        out += chunk
    return out


def _start_long_plan(tmp_path, output):
    """``cgplus plan`` on stacking n=100 (about 15 s unbounded), stderr on a pseudo-terminal for progress."""
    scene, goal = get_example("stacking", n=100)
    (tmp_path / "scene.json").write_text(json.dumps(scene))
    (tmp_path / "goal.json").write_text(json.dumps(goal))
    master, slave = pty.openpty()
    p = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "cgplus.cli",
            "plan",
            tmp_path / "scene.json",
            tmp_path / "goal.json",
            "-o",
            output,
            "--time-limit",
            "120",
        ],
        stdout=subprocess.PIPE,
        stderr=slave,
        stdin=subprocess.DEVNULL,
        text=True,
        env={**os.environ, "COLUMNS": "120", "TERM": "xterm"},
    )
    os.close(slave)
    return p, master


def _interrupt_during_search(p, master) -> tuple[int, str, str]:
    """Wait until the progress display shows the search running, then send SIGINT once."""
    try:
        seen = b""
        deadline = time.monotonic() + 60
        while b"generation" not in seen and time.monotonic() < deadline and p.poll() is None:
            seen += _read_available(master, 0.5)
        assert b"generation" in seen, f"no progress shown: {seen[-500:]!r}"
        time.sleep(0.3)
        p.send_signal(signal.SIGINT)
        t = time.monotonic()
        out, _ = p.communicate(timeout=20)
        assert time.monotonic() - t < 5, "the search did not stop promptly"
        err = seen + _read_available(master, 1.0)
        return p.returncode, out, err.decode("utf-8", "replace")
    finally:
        if p.poll() is None:
            p.kill()
        p.communicate()
        os.close(master)


def test_sigint_exits_130_and_keeps_the_old_plan(tmp_path):
    output = tmp_path / "plan.json"
    output.write_text("previous plan")
    p, master = _start_long_plan(tmp_path, output)
    rc, out, err = _interrupt_during_search(p, master)
    assert rc == 130, (rc, out, err[-500:])
    assert "Traceback" not in err and "Traceback" not in out, err
    assert "interrupted" in err and f"{output} was not written" in err
    assert output.read_text() == "previous plan"
    assert sorted(f.name for f in tmp_path.iterdir()) == ["goal.json", "plan.json", "scene.json"]  # no temporary


def test_sigint_leaves_no_output_behind(tmp_path):
    output = tmp_path / "plan.json"
    p, master = _start_long_plan(tmp_path, output)
    rc, out, err = _interrupt_during_search(p, master)
    assert rc == 130 and "Traceback" not in err, err[-500:]
    assert not output.exists()
    assert sorted(f.name for f in tmp_path.iterdir()) == ["goal.json", "scene.json"]


def test_sigint_at_start_up_is_not_swallowed(tmp_path):
    # during the imports of numpy, scipy, trimesh and coal; a library that ate the interrupt would let the
    # 15-second search run on
    output = tmp_path / "plan.json"
    scene, goal = get_example("stacking", n=100)
    (tmp_path / "scene.json").write_text(json.dumps(scene))
    (tmp_path / "goal.json").write_text(json.dumps(goal))
    for delay in (0.3, 0.6, 0.9):
        p = subprocess.Popen(
            [sys.executable, "-m", "cgplus.cli", "plan", tmp_path / "scene.json", tmp_path / "goal.json", "-o", output],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        time.sleep(delay)
        p.send_signal(signal.SIGINT)
        try:
            out, err = p.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
            p.communicate()
            pytest.fail(f"SIGINT after {delay} s was swallowed: the search ran on")
        finally:
            if p.poll() is None:
                p.kill()
                p.communicate()
        # 130, or death by SIGINT when a second delivery lands after the message (a shell shows both as 130)
        assert p.returncode in (130, -signal.SIGINT), (delay, p.returncode, err[-500:])
        assert "Traceback" not in err and err.strip().startswith("cgplus: interrupted"), err
        assert not output.exists()
