"""Judging: how good a team is and whether one training recipe beats another.

- :mod:`.stats`: intervals (Student's t, bootstrap, Wilson, Welch) and the power of a comparison;
- :mod:`.comparison`: per-arm summaries and the difference between two arms, as text and a cost table;
- :mod:`.harness`: training and judging arms over seeds (:func:`run_comparison`, the scripts' :func:`cli`);
- :mod:`.results`: the results files (``mingle/results``), their one provenance header, and
  :func:`quote`, which reads a number out of them for the book's prose;
- :mod:`.plots` and :mod:`.sweeps`: the plots of results files and of many run folders.

The evaluation itself (:data:`ACTIONS`, :data:`EVAL_SEED`, :func:`evaluate_checkpoint`) is the
training layer's (``mingle/training/evaluation.py``): a run judges its own final policy with it.

>>> import mingle
>>> mingle.judging.wilson_interval(45, 100).mean
0.45
"""

from ..training.evaluation import ACTIONS, EVAL_SEED, evaluate_checkpoint
from .comparison import (
    ALPHA,
    METRICS,
    POWER,
    both_ways,
    compare_arms,
    comparison_summary,
    compute_rows,
    compute_table,
    summarize_arm,
)
from .harness import cli, run_comparison
from .plots import plot_aggregate, plot_comparison, plot_sensing_grid
from .results import benchmark_results, command_line, provenance, quote, results_folder, results_header, write_results
from .stats import (
    CONFIDENCE,
    Interval,
    bootstrap_ci,
    detectable_difference,
    power,
    seeds_per_arm,
    t_critical,
    t_interval,
    welch_interval,
    wilson_interval,
)
from .sweeps import Curve, Run, aggregate, find_runs, frames_to_reach, read_run

__all__ = [
    "ACTIONS",
    "ALPHA",
    "CONFIDENCE",
    "EVAL_SEED",
    "METRICS",
    "POWER",
    "Curve",
    "Interval",
    "Run",
    "aggregate",
    "benchmark_results",
    "bootstrap_ci",
    "both_ways",
    "cli",
    "command_line",
    "compare_arms",
    "comparison_summary",
    "compute_rows",
    "compute_table",
    "detectable_difference",
    "evaluate_checkpoint",
    "find_runs",
    "frames_to_reach",
    "plot_aggregate",
    "plot_comparison",
    "plot_sensing_grid",
    "power",
    "provenance",
    "quote",
    "read_run",
    "results_folder",
    "results_header",
    "run_comparison",
    "seeds_per_arm",
    "summarize_arm",
    "t_critical",
    "t_interval",
    "welch_interval",
    "wilson_interval",
    "write_results",
]
