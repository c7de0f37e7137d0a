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
