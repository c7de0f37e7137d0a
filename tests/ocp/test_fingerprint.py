"""The OCP fingerprint keys the solved-motion caches on what the code does: prose edits
keep it, code edits change it."""

from __future__ import annotations

from wolfvla.ocp.synthesize import code_without_prose, ocp_fingerprint


def test_docstrings_and_comments_do_not_count_code_does():
    original = 'class Gait:\n    """Steps."""\n    knots: int = 8  # per step\n\n\ndef f(x):\n    """Doc."""\n    return x + 1\n'
    reworded = ('"""A module docstring now."""\nclass Gait:\n    """Steps, reworded."""\n\n    knots: int = 8\n\n\n'
                'def f(x):\n    # a comment\n    """Other words."""\n    return x + 1\n')
    changed = original.replace("x + 1", "x + 2")
    assert code_without_prose(original) == code_without_prose(reworded)
    assert code_without_prose(original) != code_without_prose(changed)
    assert code_without_prose('def g():\n    """Only a docstring."""\n') == "def g():\n    pass"


def test_the_fingerprint_reads_the_ocp_code_without_its_prose(monkeypatch):
    import sys

    module = sys.modules[ocp_fingerprint.__module__]  # wolfvla.ocp.synthesize (the package's name is a function)
    first = ocp_fingerprint()
    assert len(first) == 12
    monkeypatch.setattr(module, "code_without_prose", lambda source: source + "\nX = 1")
    ocp_fingerprint.cache_clear()
    try:
        assert ocp_fingerprint() != first  # every .py file's code enters the digest
    finally:
        monkeypatch.undo()
        ocp_fingerprint.cache_clear()
    assert ocp_fingerprint() == first
