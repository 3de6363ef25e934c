"""The note a nominal answer on a noisy plant carries: it was verified for one noise sequence.

A closed-loop answer at the optimum sits on a limit (a margin of ~1e-8); the plant's sensor
noise is seeded (``plant.noise_seed``), so the answer is feasible for that seed's noise and
not for every other. Measured on ``realistic`` (quintic, bisect, T_f = 1.79255 s): with noise
seeds 1 to 50 the same reference breaks the torque limit on 19 of them, by up to 0.93 %
(seed 1: 0.60 %). A robust plan (``optimize --robust``, an [uncertainty] section) gives each
sampled plant its own noise seed.
"""

from __future__ import annotations

from dualarm.scenario import Scenario

NOISE_NOTE = (
    "the plant's sensor noise is one seeded sequence (plant.noise_seed = {seed}): this answer "
    "is feasible for that sequence only, and at the optimum another seed can break a limit "
    "(realistic, quintic: 19 of 50 other seeds break the torque limit, by up to 0.93 %); for "
    "a plan that holds against the noise use --robust with an [uncertainty] section (each "
    "sampled plant draws its own noise seed; e.g. --scenario uncertain)"
)


def noise_notes(scenario: Scenario, loop: str, robust: bool) -> tuple[str, ...]:
    """``(NOISE_NOTE,)`` for a nominal closed-loop answer on a plant with sensor noise, else
    ``()``."""
    if robust or loop != "closed" or not scenario.plant.has_noise:
        return ()
    return (NOISE_NOTE.format(seed=scenario.plant.noise_seed),)
