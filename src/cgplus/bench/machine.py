"""The machine a benchmark ran on, as the tables of BENCHMARKS.md name it."""

from __future__ import annotations

import os
import platform


def machine() -> str:
    """Cores, Python version and platform, in one line."""
    return f"{os.cpu_count()} cores, Python {platform.python_version()}, {platform.machine()}, {platform.system()}"
