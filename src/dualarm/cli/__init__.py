"""Command line: ``dualarm`` (also ``python -m dualarm``).

Thin by design: parse, load the scenario, call the library, write outputs, map errors to exit
codes (0 success, 1 no feasible answer, 2 bad input, 3 a bug, 130 interrupted). Errors are one
line on stderr; ``--debug`` shows the traceback. One module per command; ``common`` holds what
they share.
"""

from dualarm.cli import (  # noqa: F401  (each module registers its commands on the app)
    animate_cmd,
    bound_cmd,
    optimize_cmd,
    reproduce_cmd,
    robustness_cmd,
    scenario_cmd,
    simulate_cmd,
    sweep_cmd,
    tradeoff_cmd,
)
from dualarm.cli.common import app

__all__ = ["app", "main"]


def main() -> None:
    """Entry point of the ``dualarm`` console script."""
    app()
