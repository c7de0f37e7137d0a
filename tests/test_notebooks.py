"""Each notebook's stored .ipynb matches its reviewed py:percent twin."""

from __future__ import annotations

from pathlib import Path

import jupytext
import nbformat
import pytest

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
TWINS = sorted(NOTEBOOKS.glob("[0-9][0-9]_*.py"))


def test_every_notebook_has_a_twin():
    assert TWINS
    assert {t.stem for t in TWINS} == {n.stem for n in NOTEBOOKS.glob("[0-9][0-9]_*.ipynb")}


@pytest.mark.parametrize("twin", TWINS, ids=lambda p: p.stem)
def test_notebook_in_sync_with_twin(twin):
    source = [c.source for c in jupytext.read(twin).cells]
    stored = [c.source for c in nbformat.read(twin.with_suffix(".ipynb"), 4).cells]
    assert stored == source, f"run scripts/build_notebooks.py {twin.stem}"
    assert twin.with_suffix(".ipynb").stat().st_size < 250_000
