"""Physics replay of plans (PyBullet, DIRECT mode): ``cgplus simulate``."""

from .replay import Drift, SimReport, simulate

__all__ = ["Drift", "SimReport", "simulate"]
