"""Many problems at once, on Ray or in this process: ``cgplus batch`` and the sweeps of ``cgplus bench``.

>>> from cgplus.batch import parse_problems, run_batch      # doctest: +SKIP
>>> result = run_batch(parse_problems("random:n=12:seeds=0-99"), "out", workers=2)  # doctest: +SKIP
"""

from .engine import Engine, Failed
from .problems import Problem, parse_problems
from .runner import BatchResult, read_results, run_batch, summary_table
from .worker import COLUMNS, Options, RowStatus, solve

__all__ = [
    "COLUMNS",
    "BatchResult",
    "Engine",
    "Failed",
    "Options",
    "Problem",
    "RowStatus",
    "parse_problems",
    "read_results",
    "run_batch",
    "solve",
    "summary_table",
]
