"""Reports: atomic JSON/CSV/figure files, rollout and GA figures, animations.

Library code here never prints; figures use the matplotlib object API (no pyplot).
"""

from dualarm.report.animation import (
    animate,
    box_corners,
    draw_frame,
    frame_indices,
    snapshot_figure,
)
from dualarm.report.comparison import TorqueSeries, as_torque_series, comparison_figure
from dualarm.report.convergence import convergence_figure
from dualarm.report.export import (
    atomic_path,
    ensure_dir,
    jsonable,
    rollout_columns,
    rollout_csv,
    rollout_table,
    save_figure_atomic,
    write_csv_atomic,
    write_json_atomic,
    write_text_atomic,
)
from dualarm.report.figures import FIGURE_NAMES, rollout_figures

__all__ = [
    "FIGURE_NAMES",
    "TorqueSeries",
    "animate",
    "as_torque_series",
    "atomic_path",
    "box_corners",
    "comparison_figure",
    "convergence_figure",
    "draw_frame",
    "ensure_dir",
    "frame_indices",
    "jsonable",
    "rollout_columns",
    "rollout_csv",
    "rollout_figures",
    "rollout_table",
    "save_figure_atomic",
    "snapshot_figure",
    "write_csv_atomic",
    "write_json_atomic",
    "write_text_atomic",
]
