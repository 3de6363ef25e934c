"""The free OCP's per-point functions compiled to C (``ocp_compiled``): the same numbers as
CasADi's SX virtual machine to the last bit, cached on disk by content, and the SX functions
themselves where compiling is off.

Reference: the SX function it was generated from, evaluated by CasADi at the same inputs.
"""

from __future__ import annotations

import shutil

import casadi as ca
import numpy as np
import pytest

from dualarm.model.system import DualArmSystem
from dualarm.plan.kinds.free import ocp_compiled
from dualarm.plan.kinds.free.ocp_model import local_functions


@pytest.fixture
def jac(paper):
    _, f_jac, _ = local_functions(DualArmSystem(paper), 0.05, 10)
    return f_jac


@pytest.mark.medium
@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler (cc) on the PATH")
def test_compiled_equals_sx_to_the_bit_and_loads_from_the_cache(jac, tmp_path, monkeypatch):
    monkeypatch.setenv("DUALARM_OCP_COMPILE", "1")
    monkeypatch.setenv("DUALARM_CASADI_CACHE", str(tmp_path))
    monkeypatch.setattr(ocp_compiled, "_loaded", {})
    c = ocp_compiled.compiled(jac)
    assert c is not jac and len(list(tmp_path.glob("dualarm-ocp-*.so"))) == 1
    rng = np.random.default_rng(0)
    for _ in range(5):
        w = np.concatenate([[1.2], [0.54, 1.39, 0.0], rng.normal(scale=0.3, size=9)])
        args = [ca.DM(w), 0.37, ca.DM(rng.uniform(-1, 1, 6)), ca.DM(np.full(6, 30.0))]
        a = np.asarray(jac(*args)).ravel()
        b = np.asarray(c(*args)).ravel()
        assert np.array_equal(a, b, equal_nan=True)  # same operations in the same order
    # a second process finds the library by its content: nothing is built again
    monkeypatch.setattr(ocp_compiled, "_loaded", {})
    monkeypatch.setattr(ocp_compiled, "_build", lambda *_: pytest.fail("rebuilt"))
    assert ocp_compiled.compiled(jac) is not jac


def test_compiling_off_gives_the_sx_function(jac, monkeypatch):
    monkeypatch.setenv("DUALARM_OCP_COMPILE", "0")
    assert not ocp_compiled.enabled()
    assert ocp_compiled.compiled(jac) is jac
