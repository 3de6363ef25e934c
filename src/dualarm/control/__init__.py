"""The paper's hybrid position/force controller (eq. 5-12)."""

from dualarm.control.hybrid import ControlOutput, HybridController

__all__ = ["ControlOutput", "HybridController"]
