"""The Python API takes what the command line takes (a scenario name, a path or a Scenario),
checks the shapes of its arguments (ValueError naming the argument and the expected shape),
and a Trajectory checks its pieces."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np
import pytest

import dualarm
from dualarm.scenario import as_scenario
from dualarm.trajectory import Trajectory, task_trajectory

PAPER_PATH = Path(str(resources.files("dualarm").joinpath("scenarios/paper.toml")))


@pytest.mark.parametrize("form", ["paper", str(PAPER_PATH), PAPER_PATH])
def test_every_entry_point_takes_a_name_a_path_or_a_scenario(paper, form):
    # before: simulate, simulate_batch and DualArmSystem failed on a name with AttributeError
    assert as_scenario(form) == paper and as_scenario(paper) is paper
    tr = task_trajectory(paper, "quintic", 2.0)
    ro = dualarm.simulate(form, tr)
    assert ro.scenario == "paper" and ro.feasible
    assert [r.feasible for r in dualarm.simulate_batch(form, [tr, tr])] == [True, True]
    assert dualarm.DualArmSystem(form).joint_angles(np.array(paper.task.start)).shape == (6,)
    assert dualarm.optimize(form, "quintic", "exact").feasible


def test_time_optimal_bound_takes_a_name():
    assert 1.0 < dualarm.time_optimal_bound("paper", grid_points=200).duration < 1.3


def test_as_scenario_refuses_other_types():
    with pytest.raises(TypeError, match="Scenario, a name or a path"):
        as_scenario(42)


@pytest.mark.parametrize(
    "call,needle",
    [
        (lambda s: s.joint_angles(np.zeros(2)), "z must have shape (3,) or (..., 3), got (2,)"),
        (lambda s: s.joint_angles("abc"), "z must be numbers"),
        (lambda s: s.velocity_maps(np.zeros(3) + 1, np.zeros(4)), "zd must have shape (3,)"),
        (lambda s: s.arm_dynamics(np.zeros(5), np.zeros(6)), "q must have shape (6,)"),
        (lambda s: s.arm_dynamics(np.zeros(6), np.zeros((2, 3))), "qd must have shape (6,)"),
        (lambda s: s.object_dynamics(np.zeros(3), np.zeros(2)), "zd must have shape (3,)"),
        (lambda s: s.grasp_matrix(np.zeros((4, 2))), "z must have shape (3,)"),
        (lambda s: s.jacobians(np.zeros(3)), "q must have shape (6,)"),
        (
            lambda s: s.inverse_dynamics(np.zeros((4, 3)), np.zeros((5, 3)), np.zeros((4, 3))),
            "leading (batch) shapes do not match: z (4, 3), zd (5, 3), zdd (4, 3)",
        ),
        (
            lambda s: s.forward_dynamics(np.zeros(3), np.zeros(3), np.zeros(3)),
            "tau must have shape (6,)",
        ),
        (lambda s: s.object_pose(np.zeros(6), arm=2), "arm must be 0 or 1"),
    ],
)
def test_model_functions_name_the_argument_of_the_wrong_shape(paper_system, call, needle):
    # before: numpy broadcasting errors (or silent garbage) from deep inside
    with pytest.raises(ValueError) as info:
        call(paper_system)
    assert needle in str(info.value)


def test_shape_checks_keep_the_batched_forms(paper_system, paper):
    z = np.array(paper.task.start) + np.zeros((7, 3))
    zd = np.full((7, 3), 0.1)
    A, B = paper_system.velocity_maps(z, zd)
    assert A.shape == B.shape == (7, 6, 3)
    assert paper_system.inverse_dynamics(z, zd, zd).shape == (7, 6)


@pytest.mark.parametrize(
    "breaks,coefs,needle",
    [
        ([0.0], np.zeros((0, 3, 2)), "breaks must have shape (P+1,)"),
        ([0.0, 1.0, 1.0], np.zeros((2, 3, 2)), "strictly increasing"),
        ([0.0, np.nan], np.zeros((1, 3, 2)), "strictly increasing"),
        ([0.0, 1.0], np.zeros((2, 3, 2)), "coefs must have shape (P, 3, K) = (1, 3, K >= 1)"),
        ([0.0, 1.0], np.zeros((1, 2, 2)), "coefs must have shape"),
        ([0.0, 1.0], np.full((1, 3, 2), np.inf), "coefs must be finite"),
    ],
)
def test_trajectory_checks_its_pieces(breaks, coefs, needle):
    with pytest.raises(ValueError) as info:
        Trajectory("bad", np.asarray(breaks, float), coefs)
    assert needle in str(info.value)


def test_trajectory_accepts_lists_as_arrays():
    tr = Trajectory("list", [0.0, 1.0], [[[1.0, 2.0], [0.0, 0.0], [3.0, 0.0]]])
    z, zd, _ = tr.evaluate(0.5)
    np.testing.assert_allclose(z, [2.0, 0.0, 3.0])
    np.testing.assert_allclose(zd, [2.0, 0.0, 0.0])
