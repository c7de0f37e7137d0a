"""Intervals for success rates: how far a rate measured on n episodes can be trusted.

Plain arithmetic on counts, outside the examiner, so that the examiner, the studies and
the reports (which must not import the examiner) state their rates the same way."""

from __future__ import annotations

import math


def wilson_interval(successes: float, n: int, z: float = 1.96) -> tuple[float, float]:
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


def rate_with_interval(successes: float, n: int) -> str:
    """'85% [64, 95] (17/20)': the rate, its 95% Wilson interval and the counts. A fractional
    count (the stairs' soft success sums a fraction per episode) prints one decimal."""
    low, high = wilson_interval(successes, n)
    count = f"{successes:.0f}" if float(successes).is_integer() else f"{successes:.1f}"
    return f"{100 * successes / n:.0f}% [{100 * low:.0f}, {100 * high:.0f}] ({count}/{n})"


def mcnemar_exact(only_first: int, only_second: int) -> float:
    """Two-sided exact McNemar p-value for two policies run on the *same* episodes: of the
    discordant episodes (``only_first`` succeeded only for the first, ``only_second`` only
    for the second), is the split further from even than chance would make it? Pairing
    removes the episodes' own difficulty, so it separates policies whose marginal
    intervals overlap. 1.0 when no episode is discordant."""
    if only_first < 0 or only_second < 0:
        raise ValueError("discordant counts must be >= 0")
    n = only_first + only_second
    if n == 0:
        return 1.0
    k = min(only_first, only_second)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2 ** n
    return min(1.0, 2 * tail)


def paired_counts(first: dict, second: dict) -> tuple[int, int, int]:
    """(pairs, only_first, only_second) over the keys both map to an outcome (True for a
    success): the discordant counts ``mcnemar_exact`` takes."""
    shared = sorted(set(first) & set(second))
    only_first = sum(bool(first[k]) and not bool(second[k]) for k in shared)
    only_second = sum(bool(second[k]) and not bool(first[k]) for k in shared)
    return len(shared), only_first, only_second
