"""The ``[uncertainty]`` section of a scenario (docs/architecture.md, "Robust planning"): how the plant may vary.

Each plant key of ``[plant]`` that is a number or a vector may carry a distribution: uniform
``{ uniform = [lo, hi] }`` (for a vector: two lists, one bound per component, or two numbers
for every component) or normal ``{ normal = { mean = m, std = s } }`` (mean and std numbers or
lists; mean defaults to the key's value in ``[plant]``). Normal draws are clipped to the key's
physical range (>= 0 or > 0); a drawn control period is rounded to a whole multiple of the
simulation step. ``samples`` (N) plants train a robust plan, ``validation`` (M) fresh ones check
it, ``confidence`` is 1 - β of the certified violation probability, ``seed`` seeds both.

Samples are reproducible one by one: sample i of a stream is drawn from its own generator,
``SeedSequence(seed, spawn_key=(stream, i))``, so the first 10 of 300 samples are the 10 samples
of N = 10, and the training, validation and shaping streams are independent. Every sample also draws its
own sensor-noise seed (used when the plant is noisy): the same sample always sees the same noise.

This module sits below :mod:`dualarm.scenario` (which parses the section through it) and knows
only the plant keys' metadata it is handed. Units: those of the plant keys (``dualarm scenario show``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from dualarm.errors import ScenarioError
from dualarm.schema import check_range, check_table, convert_value, field_meta, is_number

TRAINING, VALIDATION, SHAPING = 0, 1, 2
"""Seed streams: the N plants a robust plan is made on, the M fresh plants that check it, and
the plants a robust topp or spline learns its shape from (independent of the other two)."""
SETTINGS = ("samples", "validation", "confidence", "seed")
_COUNTS = {
    "samples": field_meta("int", check=">0"),
    "validation": field_meta("int", check=">=0"),
    "seed": field_meta("int", check=">=0"),
}
"""The integer settings and their ranges (:func:`dualarm.schema.convert_value`)."""
DEFAULTS: dict[str, Any] = {"samples": 200, "validation": 1000, "confidence": 0.999, "seed": 0}
MAX_SAMPLES = 100_000
"""The most plants ``samples``, ``validation`` (and ``robustness --samples``) may ask for: each
is one closed-loop simulation per checked duration and one plant model in memory."""
ROLLOUT_SECONDS = 5e-3
"""About one closed-loop simulation of a 2-s motion on one core [s], for the estimates."""


def samples_estimate(count: int) -> str:
    """'1,000,000,000 plants: about 58 days of simulation per checked duration on one core'"""
    seconds = count * ROLLOUT_SECONDS
    for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= size:
            return (
                f"{count:,} plants: about {seconds / size:.3g} {unit} of simulation per "
                "checked duration on one core"
            )
    return f"{count:,} plants: about {seconds:.3g} s of simulation per checked duration"


NO_DISTRIBUTION = {
    "noise_seed": "cannot carry a distribution: every sample draws its own noise seed",
    "torque_saturation": "is a switch, not a number: it cannot carry a distribution",
}
NOISE_KEYS = ("joint_angle_noise", "joint_velocity_noise")
POSITIVE_FLOOR = 1e-9
"""Normal draws of a key that must be > 0 are clipped up to this value."""


@dataclass(frozen=True)
class Distribution:
    """The distribution of one plant key: ``kind`` uniform (lo, hi) or normal (mean, std), each
    a tuple with one entry per component (``size`` components; 0 for a scalar key). ``mean``
    empty: the key's value in ``[plant]``. ``check`` is the key's range ('>0', '>=0' or '')."""

    key: str
    kind: str
    size: int
    lo: tuple[float, ...] = ()
    hi: tuple[float, ...] = ()
    mean: tuple[float, ...] = ()
    std: tuple[float, ...] = ()
    check: str = ""

    def draw(self, rng: np.random.Generator, nominal: Any) -> float | tuple[float, ...]:
        """One value of the key (a float, or a tuple for a vector key)."""
        n = max(self.size, 1)
        if self.kind == "uniform":
            x = rng.uniform(np.asarray(self.lo), np.asarray(self.hi), size=n)
        else:
            mean = np.asarray(self.mean) if self.mean else np.asarray(nominal, dtype=float)
            x = mean + np.asarray(self.std) * rng.standard_normal(n)
            if self.check == ">0":
                x = np.maximum(x, POSITIVE_FLOOR)
            elif self.check == ">=0":
                x = np.maximum(x, 0.0)
        x = np.broadcast_to(x, (n,))
        return float(x[0]) if self.size == 0 else tuple(float(v) for v in x)

    def to_dict(self) -> dict[str, Any]:
        """The TOML inline table this distribution was read from."""

        def out(v: tuple[float, ...]) -> float | list[float]:
            return v[0] if self.size == 0 else list(v)

        if self.kind == "uniform":
            return {"uniform": [out(self.lo), out(self.hi)]}
        body: dict[str, Any] = {"std": out(self.std)}
        if self.mean:
            body = {"mean": out(self.mean), **body}
        return {"normal": body}


@dataclass(frozen=True)
class UncertaintyParams:
    """The whole ``[uncertainty]`` section: the sampling settings and one distribution per
    uncertain plant key (in the order of the ``[plant]`` keys, whatever the file's order)."""

    samples: int
    validation: int
    confidence: float
    seed: int
    distributions: tuple[Distribution, ...]

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(d.key for d in self.distributions)

    def to_dict(self) -> dict[str, Any]:
        """The section as TOML-like data (reads back to an equal section)."""
        d: dict[str, Any] = {k: getattr(self, k) for k in SETTINGS}
        d.update({dist.key: dist.to_dict() for dist in self.distributions})
        return d

    def sample_values(
        self,
        nominal: Mapping[str, Any],
        dt: float,
        count: int,
        stream: int = TRAINING,
        start: int = 0,
    ) -> list[dict[str, Any]]:
        """Plant values of samples ``start`` ... ``start + count - 1`` of a seed stream.

        ``nominal`` is the ``[plant]`` section as a mapping (the means of normal distributions
        that give none, and whether the plant is noisy); ``dt`` the simulation step [s] the
        control period is rounded to. Each dict holds the drawn keys and, for a noisy plant,
        ``noise_seed``.
        """
        noisy = any(nominal.get(k, 0.0) > 0 for k in NOISE_KEYS) or any(
            k in self.keys for k in NOISE_KEYS
        )
        out = []
        for i in range(start, start + count):
            rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(stream, i)))
            values: dict[str, Any] = {
                d.key: d.draw(rng, nominal[d.key]) for d in self.distributions
            }
            noise_seed = int(rng.integers(0, 2**31 - 1))
            if noisy:
                values["noise_seed"] = noise_seed
            if "control_period" in values and values["control_period"] > 0:
                values["control_period"] = max(1, round(values["control_period"] / dt)) * dt
            out.append(values)
        return out


# ---- parsing -------------------------------------------------------------------------------------
def parse_uncertainty(
    table: Any, plant_keys: Mapping[str, Mapping[str, Any]], src: str
) -> UncertaintyParams:
    """Validate an ``[uncertainty]`` table and build :class:`UncertaintyParams`.

    ``plant_keys`` maps each ``[plant]`` key to its field metadata (``kind``, ``n``, ``check``
    as :mod:`dualarm.scenario` declares them). Every mistake is a ScenarioError naming the file
    and the key: unknown parameter, wrong type or length, negative std, lo > hi, a bound or
    mean outside the key's range, samples <= 0, confidence outside (0, 1).
    """
    check_table(table, src, "uncertainty")
    settings = {k: table.get(k, DEFAULTS[k]) for k in SETTINGS}
    for k, m in _COUNTS.items():
        v = convert_value(settings[k], m, src, f"uncertainty.{k}")
        if k != "seed" and v > MAX_SAMPLES:
            raise ScenarioError(
                src,
                f"uncertainty.{k}",
                f"must be at most {MAX_SAMPLES:,} (the cap), got {samples_estimate(v)}",
            )
    c = settings["confidence"]
    if not is_number(c) or not 0.0 < c < 1.0:
        raise ScenarioError(
            src, "uncertainty.confidence", f"must be a number in (0, 1) (open), got {c!r}"
        )
    settings["confidence"] = float(c)
    dists = {}
    for key, spec in table.items():
        if key in SETTINGS:
            continue
        where = f"uncertainty.{key}"
        if key in NO_DISTRIBUTION:
            raise ScenarioError(src, where, NO_DISTRIBUTION[key])
        if key not in plant_keys or not _random(plant_keys[key]):
            known = ", ".join([*SETTINGS, *(k for k, m in plant_keys.items() if _random(m))])
            raise ScenarioError(src, where, f"unknown parameter (known keys: {known})")
        dists[key] = _parse_distribution(key, spec, plant_keys[key], src, where)
    ordered = tuple(dists[k] for k in plant_keys if k in dists)
    return UncertaintyParams(distributions=ordered, **settings)


def _random(meta: Mapping[str, Any]) -> bool:
    """True for a plant key that may carry a distribution (a number or a vector)."""
    return meta["kind"] in ("float", "vec")


def _parse_distribution(
    key: str, spec: Any, meta: Mapping[str, Any], src: str, where: str
) -> Distribution:
    if (
        not isinstance(spec, dict)
        or len(spec) != 1
        or next(iter(spec)) not in ("uniform", "normal")
    ):
        raise ScenarioError(
            src,
            where,
            f"expected {{ uniform = [lo, hi] }} or {{ normal = {{ mean = m, std = s }} }}, "
            f"got {spec!r}",
        )
    size = meta["n"] if meta["kind"] == "vec" else 0
    check = meta["check"]
    kind, body = next(iter(spec.items()))
    where = f"{where}.{kind}"
    if kind == "uniform":
        if not isinstance(body, list) or len(body) != 2:
            raise ScenarioError(src, where, f"expected [lo, hi], got {body!r}")
        lo = _values(body[0], size, src, f"{where}[0]")
        hi = _values(body[1], size, src, f"{where}[1]")
        for j, (a, b) in enumerate(zip(lo, hi, strict=True)):
            comp = f" (component {j + 1})" if size else ""
            if a > b:
                raise ScenarioError(src, where, f"lower bound {a} above upper bound {b}{comp}")
        _check_range(lo, check, src, f"{where}[0]")
        return Distribution(key, kind, size, lo=lo, hi=hi, check=check)
    if not isinstance(body, dict) or "std" not in body or set(body) - {"mean", "std"}:
        raise ScenarioError(
            src, where, f"expected {{ mean = m, std = s }} (mean optional), got {body!r}"
        )
    std = _values(body["std"], size, src, f"{where}.std")
    if any(s < 0 for s in std):
        raise ScenarioError(src, f"{where}.std", f"must be >= 0, got {body['std']!r}")
    mean: tuple[float, ...] = ()
    if "mean" in body:
        mean = _values(body["mean"], size, src, f"{where}.mean")
        _check_range(mean, check, src, f"{where}.mean")
    return Distribution(key, kind, size, mean=mean, std=std, check=check)


def _values(v: Any, size: int, src: str, where: str) -> tuple[float, ...]:
    """One number per component: a number (every component) or, for a vector key, a list."""
    if is_number(v):
        out = (float(v),) * max(size, 1)
    elif isinstance(v, list) and size and all(is_number(x) for x in v):
        if len(v) != size:
            raise ScenarioError(src, where, f"expected {size} values, got {len(v)}")
        out = tuple(float(x) for x in v)
    else:
        want = f"a number or a list of {size} numbers" if size else "a number"
        raise ScenarioError(src, where, f"expected {want}, got {v!r}")
    if not all(math.isfinite(x) for x in out):
        raise ScenarioError(src, where, f"must be finite, got {v!r}")
    return out


def _check_range(values: tuple[float, ...], check: str, src: str, where: str) -> None:
    for x in values:
        check_range(x, check, src, where, " (a physical value)")
