"""``python -m dualarm``."""

from dualarm.cli import main

main()
