"""The sweep file's schema: its fields, the random distributions and the counts' bounds.

The file itself is described in :mod:`morphomove.batch.sweep`; this module only validates
its shape (pydantic, unknown fields refused) and draws one value of a distribution.
"""

from __future__ import annotations

import math
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, model_validator

MAX_TRIALS = 1_000_000
"""Most trials one sweep file may ask for (a typo such as ``seeds: 10000000`` fails at once):
the count is worked out from the file (cells x controllers x seeds, a grid's cells as the
product of its axes' lengths) before any cell is built."""

MAX_INTEGER = 2**62
"""Largest magnitude of an ``integers:`` bound: its draws stay 64-bit integers."""


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Distribution(_Model):
    """One random parameter: exactly one of ``uniform``, ``loguniform`` (``[low, high]``, both
    > 0), ``integers`` (``[low, high]``, both included) or ``choice`` (values)."""

    uniform: tuple[float, float] | None = None
    loguniform: tuple[float, float] | None = None
    integers: tuple[int, int] | None = None
    choice: tuple[Any, ...] | None = None

    @model_validator(mode="after")
    def _one(self) -> Distribution:
        given = [k for k, v in self.__dict__.items() if v is not None]
        if len(given) != 1:
            raise ValueError(
                f"give exactly one of uniform, loguniform, integers, choice (got {given or 'none'})"
            )
        for name in ("uniform", "loguniform", "integers"):
            lo_hi = getattr(self, name)
            if lo_hi is not None and not lo_hi[0] <= lo_hi[1]:
                raise ValueError(f"{name}: low {lo_hi[0]} is above high {lo_hi[1]}")
            if lo_hi is not None and not all(math.isfinite(v) for v in lo_hi):
                raise ValueError(f"{name}: the bounds must be finite")
        if self.integers is not None and not all(abs(v) <= MAX_INTEGER for v in self.integers):
            raise ValueError(f"integers: the bounds must be within +-{MAX_INTEGER} (2**62)")
        if self.loguniform is not None and self.loguniform[0] <= 0:
            raise ValueError("loguniform: the bounds must be > 0")
        if self.choice is not None and not self.choice:
            raise ValueError("choice: give at least one value")
        return self


class RandomSpec(_Model):
    """``random:``: ``samples`` cells drawn from ``params``."""

    samples: Annotated[int, Field(strict=True, ge=1, le=MAX_TRIALS)]
    params: dict[str, Distribution]


class SweepSpec(_Model):
    """The sweep file (module docstring)."""

    kind: str = "walk"
    experiment: str | None = None
    scenario: str | None = None
    controllers: tuple[str, ...] | None = None
    sim: str | None = None
    seeds: Annotated[int, Field(strict=True, ge=1, le=MAX_TRIALS)] = 1
    seed: Annotated[int, Field(strict=True, ge=0)] = 0
    fixed: dict[str, Any] = Field(default_factory=dict)
    grid: dict[str, list[Any]] = Field(default_factory=dict)
    random: RandomSpec | None = None


def draw(rng: Any, dist: Distribution) -> Any:
    """One value of ``dist`` drawn with generator ``rng``."""
    if dist.uniform is not None:
        return float(rng.uniform(*dist.uniform))
    if dist.loguniform is not None:
        lo, hi = (math.log(v) for v in dist.loguniform)
        return float(math.exp(rng.uniform(lo, hi)))
    if dist.integers is not None:
        return int(rng.integers(dist.integers[0], dist.integers[1] + 1))
    assert dist.choice is not None
    return dist.choice[int(rng.integers(len(dist.choice)))]
