"""The comparison table (Table II's layout): measured rows averaged over the tasks they
were run on, cells never run read "-", the paper's published rows kept apart and marked."""

from __future__ import annotations

import pandas as pd

from wolfvla.reports.published import TABLE_I_GROOT, TABLE_I_GROOT_ALL
from wolfvla.reports.tables import comparison_table


def _aggregate(rows):
    return pd.DataFrame([{"family": f, "horizon": h, "distractors": d, "success": s, "soft_success": soft}
                         for f, h, d, s, soft in rows])


def test_comparison_rows_average_the_tasks_and_mark_the_published_ones():
    measured = _aggregate([("walk_forward", "S", False, 100.0, None), ("walk_forward", "S", True, 50.0, None),
                           ("stairs_up", "S", False, 0.0, 40.0), ("stairs_up", "S", True, 0.0, 20.0)])
    markdown, latex = comparison_table({"ours": measured})
    ours = next(line for line in markdown.splitlines() if line.startswith("| ours"))
    cells = [c.strip() for c in ours.strip("|").split("|")]
    # stairs count by their soft success, as in the paper; M and L were not run
    assert cells == ["ours", "70.0", "35.0", "-", "-", "-", "-", "52.5"]
    assert "| ACT (published) | 8.3 | 0.0 | 0.0 | 0.0 | 0.0 | 0.0 | 1.4 |" in markdown
    assert r"\begin{tabular}" in latex and "ACT (published)" in latex
    only_walks, _ = comparison_table({"ours": measured}, published={}, families=("walk_forward",))
    assert "| ours | 100.0 | 50.0 |" in only_walks and "published" not in only_walks


def test_the_published_table_i_all_row_is_the_mean_of_its_tasks():
    for setting, value in TABLE_I_GROOT_ALL.items():
        mean = sum(task[setting] for task in TABLE_I_GROOT.values()) / len(TABLE_I_GROOT)
        assert abs(mean - value) < 0.15, (setting, mean, value)


def test_stairs_episodes_count_the_fraction_of_levels_reached_not_a_success():
    """An episode that climbed one of three levels adds 1/3 to the stairs' count (the
    paper's SSR), as the aggregate's soft success does; it is not a full success."""
    from wolfvla.reports.tables import success_intervals_table, task_counts

    records = [{"family": "stairs_up", "success": False, "soft_success": 1 / 3, "fell": True},
               {"family": "stairs_up", "success": True, "soft_success": 1.0, "fell": False},
               {"family": "stairs_up", "success": False, "soft_success": None, "fell": True},
               {"family": "walk_forward", "success": True, "soft_success": None, "fell": False}]
    score, n = task_counts(records, "stairs_up")
    assert n == 3 and abs(score - 4 / 3) < 1e-12
    assert task_counts(records, "walk_forward") == (1.0, 1)
    markdown, _ = success_intervals_table({"ours": records})
    assert "44% [" in markdown and "(1.3/3)" in markdown and "(1/1)" in markdown
