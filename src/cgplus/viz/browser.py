"""A headless Chromium that opens a served viewer page and captures it (``cgplus view --screenshot``).

How a screenshot is taken, honestly through a real browser:

1. Chromium starts headless with a fresh, empty profile and a DevTools port,
   and opens the page; it draws WebGL in software (SwiftShader), no GPU needed.
2. The viewer waits until that browser connects to its websocket and has
   drawn a frame of the scene: viser's ``get_render`` asks the client for a
   frame of its canvas, which returns only once the scene messages are
   applied and rendered.
3. ``Page.captureScreenshot`` over the Chrome DevTools protocol captures the
   whole page: the 3D view, the labels and the side panel.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import urllib.request
from contextlib import contextmanager

from .._optional import MissingDependency
from ..errors import CgplusError

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "chrome")
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
    "--mute-audio",
)
"""Launch flags known to work in containers (no sandbox, no GPU, no network side-traffic)."""


class BrowserUnavailable(MissingDependency):
    """No Chromium to take the screenshot with (the message says how to install one): a missing optional
    dependency, exit 2 on the command line."""


def find_browser() -> str:
    """Path of a Chromium executable: ``$CGPLUS_CHROMIUM``, else the first of :data:`BROWSERS` on the PATH."""
    env = os.environ.get("CGPLUS_CHROMIUM")
    if env:
        return env
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    raise BrowserUnavailable(
        "a screenshot needs Chromium (headless): apt-get install chromium, or set CGPLUS_CHROMIUM to its path"
    )


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextmanager
def headless_browser(url: str, width: int, height: int, timeout: float = 30.0):
    """Run a headless Chromium on ``url``; yields its DevTools port; the browser and its profile go afterwards."""
    exe = find_browser()
    port = _free_port()
    # Chromium's helper processes may still write the profile as it goes: a leftover file is no error
    with tempfile.TemporaryDirectory(prefix="cgplus-chromium-", ignore_cleanup_errors=True) as profile:
        cmd = [exe, *FLAGS, f"--user-data-dir={profile}", f"--remote-debugging-port={port}",
               f"--window-size={width},{height}", url]  # fmt: skip
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        try:
            yield port
        finally:
            _stop_group(proc)


def _stop_group(proc: subprocess.Popen) -> None:
    """Stop the browser with its renderer and GPU helpers (its own session: one process group)."""
    for sig, wait in ((signal.SIGTERM, 10), (signal.SIGKILL, None)):
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, sig)
        try:
            proc.wait(timeout=wait)
            return
        except subprocess.TimeoutExpired:
            continue


def _page_socket(port: int, deadline: float) -> str:
    """The DevTools websocket URL of the browser's page."""
    last = None
    while time.monotonic() < deadline:
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=2) as r:
                for target in json.load(r):
                    if target.get("type") == "page" and target.get("webSocketDebuggerUrl"):
                        return target["webSocketDebuggerUrl"]
        except OSError as exc:  # not listening yet
            last = exc
        time.sleep(0.2)
    raise CgplusError(f"headless Chromium did not open its DevTools port in time ({last})")


def capture_page(port: int, timeout: float = 30.0, script: str | None = None) -> bytes:
    """PNG bytes of the browser's page, captured over the DevTools protocol (``Page.captureScreenshot``).

    ``script``, when given, is evaluated in the page first (e.g. to dismiss a notification).
    """
    from websockets.sync.client import connect

    deadline = time.monotonic() + timeout
    with connect(_page_socket(port, deadline), max_size=None, open_timeout=timeout) as ws:

        def call(i: int, method: str, params: dict) -> dict:
            ws.send(json.dumps({"id": i, "method": method, "params": params}))
            while True:
                msg = json.loads(ws.recv(timeout=max(1.0, deadline - time.monotonic())))
                if msg.get("id") == i:
                    if "error" in msg:
                        raise CgplusError(f"headless Chromium: {method} failed: {msg['error']}")
                    return msg["result"]

        if script:
            call(1, "Runtime.evaluate", {"expression": script})
        return base64.b64decode(call(2, "Page.captureScreenshot", {"format": "png"})["data"])
