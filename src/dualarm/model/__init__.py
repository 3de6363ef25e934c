"""The dual-arm model: planar arms, the rigid object, the grasp and the closed chain."""

from dualarm.model.arm import ArmModel
from dualarm.model.body import ObjectModel
from dualarm.model.grasp import Grasp, pseudo_inverse
from dualarm.model.limits import Limits
from dualarm.model.system import DualArmSystem

__all__ = ["ArmModel", "DualArmSystem", "Grasp", "Limits", "ObjectModel", "pseudo_inverse"]
