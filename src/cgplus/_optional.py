"""Optional heavy dependencies, imported only by the commands that need them.

>>> pybullet = require("pybullet", extra="sim")          # doctest: +SKIP
"""

from __future__ import annotations

import importlib
from types import ModuleType

from .errors import CgplusError


class MissingDependency(CgplusError, ImportError):
    """An optional dependency is not installed; the message names the extra that provides it."""


def require(module: str, *, extra: str) -> ModuleType:
    """Import ``module`` or raise :class:`MissingDependency` naming ``pip install 'cgplus[extra]'``."""
    try:
        return importlib.import_module(module)
    except ImportError as err:
        top = module.split(".")[0]
        if err.name is not None and err.name.split(".")[0] != top:
            raise  # the module is there but something it imports is broken: show that
        raise MissingDependency(f"this needs the optional dependency {top!r}: pip install 'cgplus[{extra}]'") from None
