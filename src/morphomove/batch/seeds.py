"""Trial seeds from one root seed: ``numpy.random.SeedSequence(root).spawn(n)``.

Each child sequence is turned into one 32-bit integer (its first state word), the ``seed`` a
plant takes (:func:`morphomove.sim.registry.make_plant`). Children of a ``SeedSequence`` are
statistically independent streams (NumPy's parallel random number generation guide), so
trials seeded this way do not share draws, and the list depends only on ``root`` and ``n``:
the same on every backend and for any number of workers.
"""

from __future__ import annotations

import numpy as np

SAMPLER_KEY = 1
"""Second entropy word of the generator that draws a random sweep's parameter values
(``SeedSequence([root, SAMPLER_KEY])``): a stream of its own, apart from the trial seeds."""


def spawn_seeds(root: int, n: int) -> list[int]:
    """``n`` independent trial seeds derived from ``root`` (each in ``[0, 2**32)``).

    Parameters
    ----------
    root : int
        The root seed (>= 0), e.g. ``sweep --seed``.
    n : int
        How many seeds (>= 0).
    """
    children = np.random.SeedSequence(root).spawn(n)
    return [int(c.generate_state(1, np.uint32)[0]) for c in children]


def sampler(root: int) -> np.random.Generator:
    """The generator of a random sweep's parameter draws for root seed ``root``."""
    return np.random.default_rng(np.random.SeedSequence([root, SAMPLER_KEY]))
