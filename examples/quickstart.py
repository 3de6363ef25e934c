"""Quick start: plan the paper's task with the controller in the loop, and compare.

Run with ``python examples/quickstart.py [SCENARIO]`` (default ``paper``).
"""

import sys

import numpy as np

import dualarm


def main(name: str = "paper") -> None:
    sc = dualarm.load_scenario(name)
    exact = dualarm.optimize(sc, trajectory="quintic", method="exact")  # open loop, closed form
    closed = dualarm.optimize(sc, trajectory="quintic", method="bisect")  # controller in the loop
    print(
        f"{sc.name}: open-loop optimum {exact.duration:.6f} s, "
        f"closed-loop optimum {closed.duration:.6f} s"
    )
    print(f"  binding: {closed.binding.describe()}")
    # execute the open-loop plan with the controller: does it stay inside the torque limits?
    ro = dualarm.simulate(sc, exact.reference)
    peak = np.max(np.abs(ro.tau) / ro.limits["torque_max"])
    print(
        f"  the open-loop plan executed by the controller peaks at {100 * peak:.1f} % of the "
        "torque limit"
    )
    print(closed.polynomial_text())


if __name__ == "__main__":
    main(*sys.argv[1:])
