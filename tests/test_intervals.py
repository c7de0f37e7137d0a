"""Wilson intervals: inside [0, 1], honest at 0/n and n/n, the textbook values."""

import pytest

from wolfvla.intervals import rate_with_interval, wilson_interval


def test_wilson_interval_values_and_edges():
    low, high = wilson_interval(17, 20)
    assert (round(100 * low), round(100 * high)) == (64, 95)
    assert wilson_interval(0, 20)[0] == 0.0 and 0.15 < wilson_interval(0, 20)[1] < 0.17
    assert wilson_interval(20, 20)[1] == 1.0 and 0.83 < wilson_interval(20, 20)[0] < 0.85
    assert rate_with_interval(17, 20) == "85% [64, 95] (17/20)"
    with pytest.raises(ValueError):
        wilson_interval(3, 2)
    with pytest.raises(ValueError):
        wilson_interval(0, 0)


def test_exact_mcnemar_values_and_pairing():
    from wolfvla.intervals import mcnemar_exact, paired_counts

    assert mcnemar_exact(0, 0) == 1.0
    assert mcnemar_exact(5, 5) == 1.0
    assert mcnemar_exact(0, 6) == pytest.approx(2 / 64)  # all six discordant pairs one way
    assert mcnemar_exact(1, 9) == pytest.approx(2 * 11 / 1024)
    assert mcnemar_exact(9, 1) == mcnemar_exact(1, 9)
    assert paired_counts({"a": True, "b": False, "c": True, "x": True},
                         {"a": True, "b": True, "c": False, "y": False}) == (3, 1, 1)
    with pytest.raises(ValueError):
        mcnemar_exact(-1, 2)
