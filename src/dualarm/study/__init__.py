"""Studies: many plans computed and written together. ``paper`` is the paper's study
(``dualarm reproduce``): its cases and their outputs; ``robust`` its robust row."""

from dualarm.study.outputs import (
    markdown_table,
    robust_table,
    study_rows,
    study_table,
    write_study,
)
from dualarm.study.paper import PAPER_TF, StudyCase, bound_summary, run_case
from dualarm.study.robust import (
    ROBUST_KINDS,
    RobustCase,
    robust_figures,
    robust_rows,
    run_robust_case,
)

__all__ = [
    "PAPER_TF",
    "ROBUST_KINDS",
    "RobustCase",
    "StudyCase",
    "bound_summary",
    "markdown_table",
    "robust_figures",
    "robust_rows",
    "robust_table",
    "run_case",
    "run_robust_case",
    "study_rows",
    "study_table",
    "write_study",
]
