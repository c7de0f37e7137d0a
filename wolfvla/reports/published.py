"""The paper's published success rates (Tables I and II), typed from
``../shared/paper/wolf-vla-paper.tex``, so that our measured rows can stand beside them,
marked as published and never mistaken for a re-measurement.

Keys: (family, horizon, distractors) -> success %; for the stairs families the paper's
"Succ." is the soft success rate. Table II gives only the "All" row of each baseline.
"""

from __future__ import annotations

SETTINGS = [(h, d) for h in ("S", "M", "L") for d in (False, True)]


def _row(*values: float) -> dict[tuple[str, bool], float]:
    return dict(zip(SETTINGS, values))


# Table I, GR00T-N1 fine-tuned on the WOLF-VLA dataset (20 episodes per cell)
TABLE_I_GROOT = {
    "walk_forward": _row(95.0, 100.0, 100.0, 100.0, 100.0, 100.0),
    "walk_around": _row(100.0, 5.0, 60.0, 0.0, 0.0, 0.0),
    "stairs_up": _row(55.0, 46.7, 48.3, 63.3, 48.3, 50.0),
    "stairs_up_down": _row(35.0, 35.0, 37.5, 45.0, 45.8, 68.3),
}
TABLE_I_GROOT_ALL = _row(71.3, 46.7, 61.5, 52.1, 48.5, 54.6)
TABLE_I_GROOT_AVERAGE = 55.3

# Table II, baselines "trained using the same observation and action representation"
TABLE_II_ALL = {
    "ACT (published)": (_row(8.3, 0.0, 0.0, 0.0, 0.0, 0.0), 1.4),
    "PI05 (published)": (_row(0.0, 0.0, 0.0, 0.0, 0.0, 0.0), 0.0),
}

# Table III, the ablations of GR00T-N1 (success %, stairs: soft success); row title -> task rows.
# The paper prints W.CS.U's first cell as "55.0.0", read here as 55.0 (Table I's value).
TABLE_III = {
    "Groot-N1": TABLE_I_GROOT,
    "Groot-N1 w.o spatial info": {
        "walk_forward": _row(95.0, 100.0, 100.0, 100.0, 100.0, 100.0),
        "walk_around": _row(85.0, 5.0, 30.0, 0.0, 0.0, 0.0),
        "stairs_up": _row(61.7, 3.3, 68.3, 60.0, 50.0, 10.0),
        "stairs_up_down": _row(31.7, 4.2, 51.7, 50.0, 49.2, 4.2),
    },
    "Groot-N1 w.o language": {
        "walk_forward": _row(95.0, 100.0, 100.0, 100.0, 100.0, 100.0),
        "walk_around": _row(90.0, 5.0, 20.0, 0.0, 0.0, 0.0),
        "stairs_up": _row(53.3, 0.0, 51.7, 48.3, 55.0, 21.7),
        "stairs_up_down": _row(35.8, 3.3, 45.8, 59.2, 45.8, 6.7),
    },
    "Groot-N1 + Instruction paraphrasing": {
        "walk_forward": _row(95.0, 100.0, 100.0, 100.0, 100.0, 100.0),
        "walk_around": _row(80.0, 10.0, 45.0, 0.0, 0.0, 0.0),
        "stairs_up": _row(68.3, 35.0, 51.7, 50.0, 55.0, 48.3),
        "stairs_up_down": _row(40.0, 35.0, 40.0, 35.0, 55.0, 45.8),
    },
    "Groot-N1 w.o vision": {
        "walk_forward": _row(20.0, 15.0, 0.0, 0.0, 0.0, 0.0),
        "walk_around": _row(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        "stairs_up": _row(23.3, 21.7, 8.3, 8.3, 0.0, 5.0),
        "stairs_up_down": _row(31.7, 30.8, 0.0, 2.5, 1.7, 2.5),
    },
}

# The dataset statistics table ("WOLF-VLA dataset episode statistics"): episodes, mean seconds
DATASET_STATISTICS = {
    "walk_forward": (2874, 13.5),
    "walk_around": (8234, 43.2),
    "stairs_up": (2358, 21.6),
    "stairs_up_down": (1810, 33.6),
}
DATASET_STATISTICS_TOTAL = (15276, 28.0)
