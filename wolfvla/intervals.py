"""Intervals for success rates: how far a rate measured on n episodes can be trusted.

Plain arithmetic on counts, outside the examiner, so that the examiner, the studies and
the reports (which must not import the examiner) state their rates the same way."""

from __future__ import annotations

import math


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval (95% by default) of a binomial rate, in [0, 1]; unlike
    the normal approximation it stays inside [0, 1] and is honest at 0/n and n/n."""
    if n <= 0:
        raise ValueError("an interval needs at least one episode")
    if not 0 <= successes <= n:
        raise ValueError(f"successes must lie in [0, {n}], got {successes}")
    p = successes / n
    denominator = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denominator
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denominator
    return max(0.0, centre - half), min(1.0, centre + half)


def rate_with_interval(successes: int, n: int) -> str:
    """'85% [64, 95] (17/20)': the rate, its 95% Wilson interval and the counts."""
    low, high = wilson_interval(successes, n)
    return f"{100 * successes / n:.0f}% [{100 * low:.0f}, {100 * high:.0f}] ({successes}/{n})"
