"""Studies: many plans computed and written together. ``paper`` is the paper's study
(``dualarm reproduce``): its cases and their outputs; ``fastest`` its second part, the
closed-loop-verified fastest kinds (topp, spline, free); ``robust`` its robust rows;
``distribution`` its load-distribution rows."""

from dualarm.study.distribution_rows import (
    DISTRIBUTION_KINDS,
    DistributionCase,
    run_distribution_case,
)
from dualarm.study.fastest import FAST_KINDS, FastCase, run_fast_case
from dualarm.study.outputs import (
    distribution_table,
    fast_rows,
    fast_table,
    markdown_table,
    robust_table,
    study_rows,
    study_table,
    write_study,
)
from dualarm.study.paper import PAPER_TF, StudyCase, bound_summary, paper_duration, run_case
from dualarm.study.robust_rows import (
    ROBUST_KINDS,
    RobustCase,
    robust_figures,
    robust_rows,
    run_robust_case,
)

__all__ = [
    "DISTRIBUTION_KINDS",
    "FAST_KINDS",
    "PAPER_TF",
    "ROBUST_KINDS",
    "DistributionCase",
    "FastCase",
    "RobustCase",
    "StudyCase",
    "bound_summary",
    "distribution_table",
    "fast_rows",
    "fast_table",
    "markdown_table",
    "paper_duration",
    "robust_figures",
    "robust_rows",
    "robust_table",
    "run_case",
    "run_distribution_case",
    "run_fast_case",
    "run_robust_case",
    "study_rows",
    "study_table",
    "write_study",
]
