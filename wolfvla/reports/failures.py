"""Why episodes failed, per family: a fall, or, upright, the first goal condition the end
state missed (``wolfvla.task.success``: too far from the goal, heading wrong, still moving,
not squatted deep enough, not back up, stairs not all climbed), read from each record's
``end`` (``SuccessTracker.end_state``). A success rate says how often; this says what to fix.
"""

from __future__ import annotations

from collections import Counter
from statistics import median

from wolfvla.task.success import PLACE_GOALS, SuccessCriteria

REASONS = ("fell", "far from the goal", "heading wrong", "still moving", "not squatted deep",
           "not back up", "stairs not all climbed", "goal not held", "no end state recorded")


def failure_reason(record: dict, criteria: SuccessCriteria = SuccessCriteria()) -> str | None:
    """The first condition a failed episode missed (``REASONS``); None for a success.
    Records written before ``end`` existed say so."""
    if record["success"]:
        return None
    if record["fell"]:
        return "fell"
    end = record.get("end")
    if end is None:
        return "no end state recorded"
    family = record["family"]
    if family in PLACE_GOALS:
        if end["goal_distance_m"] >= criteria.position_tol_m:
            return "far from the goal"
        if end["heading_error_deg"] >= criteria.yaw_tol_deg:
            return "heading wrong"
    elif family == "squat":
        if not end["squatted"]:
            return "not squatted deep"
        if abs(end["base_drop_m"]) >= criteria.stand_tol_m:
            return "not back up"
    elif (record.get("soft_success") or 0.0) < 1.0:
        return "stairs not all climbed"
    return "goal not held" if end["still"] else "still moving"


def failure_table(records: list[dict], families: tuple[str, ...]) -> str:
    """Markdown: per family, the episodes, the successes and each reason's count; below it,
    the median distance to the goal of the walking families' upright failures."""
    reasons_of = [(r, failure_reason(r)) for r in records]
    present = [f for f in families if any(r["family"] == f for r in records)]
    counts = {f: Counter(reason for r, reason in reasons_of if r["family"] == f) for f in present}
    reasons = [reason for reason in REASONS if any(c[reason] for c in counts.values())]
    lines = ["| family | n | success | " + " | ".join(reasons) + " |", "|---" * (3 + len(reasons)) + "|"]
    for family in present:
        c = counts[family]
        n = sum(c.values())
        lines.append(f"| {family} | {n} | {c[None]} | " + " | ".join(str(c[reason]) for reason in reasons) + " |")
    distances = {f: [r["end"]["goal_distance_m"] for r, reason in reasons_of if r["family"] == f and r.get("end")
                     and reason not in (None, "fell")] for f in present if f in PLACE_GOALS}
    medians = [f"{f} {median(d):.2f} m (n={len(d)})" for f, d in distances.items() if d]
    if medians:
        lines += ["", "Upright failures, median distance of the feet midpoint to the goal at the end: "
                  + ", ".join(medians) + "."]
    return "\n".join(lines)
