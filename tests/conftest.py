"""Shared fixtures: the built-in ``paper`` scenario, its model, and another robot (read-only)."""

from __future__ import annotations

import dataclasses
import os

import pytest

import dualarm

# The free OCP's per-point functions run as CasADi SX in the suite (the same answers to the bit,
# tests/plan/kinds/free/test_ocp_compiled.py checks the compiled ones): compiling a C library for
# each of the suite's OCP sizes would cost a fresh clone about 30 s of gcc.
os.environ.setdefault("DUALARM_OCP_COMPILE", "0")


@pytest.fixture(scope="session")
def paper():
    """The ``paper`` scenario (frozen dataclasses, safe to share)."""
    return dualarm.load_scenario("paper")


@pytest.fixture(scope="session")
def paper_system(paper):
    """DualArmSystem of the ``paper`` scenario."""
    return dualarm.DualArmSystem(paper)


@pytest.fixture(scope="session")
def long_arms(paper):
    """Another robot: longer, lighter arms (1.0 / 0.6 / 0.2 m links) with 25 N m motors and
    its own goal (1.2, 1.9, 0.4), so that no check holds for the defaults alone."""
    arms = tuple(
        dataclasses.replace(
            a,
            link_lengths=(1.0, 0.6, 0.2),
            link_com=(0.5, 0.3, 0.1),
            link_masses=(2.0, 1.0, 0.5),
            torque_max=(25.0, 25.0, 25.0),
        )
        for a in paper.arms
    )
    return paper.replace(
        name="long-arms", arms=arms, task=dataclasses.replace(paper.task, goal=(1.2, 1.9, 0.4))
    )
