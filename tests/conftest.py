"""Shared fixtures: the built-in ``paper`` scenario and its model (both read-only)."""

from __future__ import annotations

import pytest

import dualarm


@pytest.fixture(scope="session")
def paper():
    """The ``paper`` scenario (frozen dataclasses, safe to share)."""
    return dualarm.load_scenario("paper")


@pytest.fixture(scope="session")
def paper_system(paper):
    """DualArmSystem of the ``paper`` scenario."""
    return dualarm.DualArmSystem(paper)
