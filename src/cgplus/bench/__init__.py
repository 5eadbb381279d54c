"""Benchmarks (paper section V): stacking scaling against a classical planner, built-in scenarios."""

from .runner import run_bench, run_scenarios, run_stacking

__all__ = ["run_bench", "run_stacking", "run_scenarios"]
