"""Every estimator and test navbench reports: pure functions of episode rows, with fixed random
states.

- :mod:`~navbench.stats.intervals`: Wilson intervals of success, percentile-bootstrap means
  and medians, SPL;
- :mod:`~navbench.stats.paired`: McNemar's and Wilcoxon's paired tests, Holm's correction,
  paired differences;
- :mod:`~navbench.stats.summaries`: a method's summary, ``baselines.csv``'s row, failures by
  outcome, the spread across planner seeds;
- :mod:`~navbench.stats.seeds`: one recipe over its training seeds (rliable's IQM, stratified
  bootstrap intervals, performance profiles).

The formulas and their references are in ``docs/metrics.md``.
"""

from navbench.stats.intervals import (
    BOOTSTRAP_RESAMPLES,
    CONFIDENCE,
    METRICS,
    RANDOM_STATE,
    Estimate,
    bootstrap,
    spl,
    spl_estimate,
    spl_terms,
    success_rate,
    wilson_interval,
)
from navbench.stats.paired import Paired, holm, mcnemar, paired_comparison, wilcoxon
from navbench.stats.summaries import (
    baseline_row,
    failure_breakdown,
    seed_spread,
    summarise_method,
)

__all__ = [
    "BOOTSTRAP_RESAMPLES",
    "CONFIDENCE",
    "METRICS",
    "RANDOM_STATE",
    "Estimate",
    "Paired",
    "baseline_row",
    "bootstrap",
    "failure_breakdown",
    "holm",
    "mcnemar",
    "paired_comparison",
    "seed_spread",
    "spl",
    "spl_estimate",
    "spl_terms",
    "success_rate",
    "summarise_method",
    "wilcoxon",
    "wilson_interval",
]
