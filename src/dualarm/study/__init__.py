"""Studies: many plans computed and written together. ``paper`` is the paper's study
(``dualarm reproduce``): its cases and their outputs."""

from dualarm.study.outputs import markdown_table, study_rows, study_table, write_study
from dualarm.study.paper import PAPER_TF, StudyCase, bound_summary, paper_duration, run_case

__all__ = [
    "PAPER_TF",
    "StudyCase",
    "bound_summary",
    "markdown_table",
    "paper_duration",
    "run_case",
    "study_rows",
    "study_table",
    "write_study",
]
