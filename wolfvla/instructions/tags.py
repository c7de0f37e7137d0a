"""The spatial tags of the instructions: ``<DIST>..</DIST>`` and ``<HEIGHT>..</HEIGHT>``.

DIST holds the target's distance or spatial position, HEIGHT the stepping (stair rise)
or squat height when it differs from the default. Values are written in a fixed,
parseable form (``1.35 m``, ``40 degrees left``), so a policy, a test or the
no-vision baseline can read them back.
"""

from __future__ import annotations

import re

TAGS = ("DIST", "HEIGHT")
_TAG_RE = re.compile(r"<(DIST|HEIGHT)>(.*?)</\1>")
_NUMBER = re.compile(r"-?\d+(?:\.\d+)?")


def tag(name: str, content: str) -> str:
    if name not in TAGS:
        raise ValueError(f"unknown tag {name!r}; tags are {TAGS}")
    return f"<{name}>{content}</{name}>"


def metres(value: float) -> str:
    return f"{value:.2f} m"


def degrees(angle_rad: float) -> str:
    import math

    side = "left" if angle_rad >= 0 else "right"
    return f"{abs(math.degrees(angle_rad)):.0f} degrees {side}"


def find_tags(text: str) -> dict[str, list[str]]:
    """Tag name -> contents, in order of appearance."""
    out: dict[str, list[str]] = {}
    for name, content in _TAG_RE.findall(text):
        out.setdefault(name, []).append(content)
    return out


def well_formed(text: str) -> bool:
    """Every opening tag is closed, none is nested, nothing else looks like a tag."""
    stripped = _TAG_RE.sub("", text)
    if "<" in stripped or ">" in stripped:
        return False
    return all("<" not in c and ">" not in c for contents in find_tags(text).values() for c in contents)


def numbers(content: str) -> list[float]:
    return [float(v) for v in _NUMBER.findall(content)]


def signed_angle(content: str) -> float:
    """'40 degrees right' -> -40 (degrees)."""
    (value,) = numbers(content)
    return -value if "right" in content else value


_DANGLING = re.compile(r"(?:\b(?:of|to|it is|is|at)\s+)?<(DIST|HEIGHT)>(.*?)</\1>")


def strip_tags(text: str) -> str:
    """The instruction without its spatial information: tags, their contents and the
    word that introduced them ("of", "to", "it is") removed."""
    text = _DANGLING.sub("", text)
    text = re.sub(r"\s+([,.;:!?])", r"\1", text)
    text = re.sub(r"[;,:]+\.", ".", text)
    text = re.sub(r",\s*,", ",", text)
    text = re.sub(r"\(\s*\)", "", text)
    return re.sub(r"\s{2,}", " ", text).strip()
