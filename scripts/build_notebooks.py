"""Regenerate notebooks/*.ipynb from their py:percent twins and store fresh outputs.

The ``.py`` twin is the source that is edited and reviewed; this script writes the
``.ipynb`` (jupytext), executes it in smoke mode (``WOLFVLA_SMOKE=1``) with the cells
marked ``# NBVAL_SKIP`` (interactive viewers) left unexecuted, and keeps the stored
outputs small. Run: ``.venv/bin/python scripts/build_notebooks.py [NAME ...]``.
"""

from __future__ import annotations

import copy
import os
import sys
from pathlib import Path

import jupytext
import nbformat
from nbclient import NotebookClient

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
MAX_OUTPUT_BYTES = 250_000


def build(twin: Path) -> Path:
    notebook = jupytext.read(twin)
    runnable = copy.deepcopy(notebook)
    for cell in runnable.cells:
        if cell.cell_type == "code" and "NBVAL_SKIP" in cell.source:
            cell.source = "pass  # NBVAL_SKIP: interactive cell, not run here"
    os.environ["WOLFVLA_SMOKE"] = "1"
    NotebookClient(runnable, timeout=900, kernel_name="python3",
                   resources={"metadata": {"path": str(NOTEBOOKS)}}).execute()
    for cell, ran in zip(notebook.cells, runnable.cells):
        if cell.cell_type == "code":
            cell.outputs = [] if "NBVAL_SKIP" in cell.source else ran.outputs
            cell.execution_count = None if "NBVAL_SKIP" in cell.source else ran.execution_count
    out = twin.with_suffix(".ipynb")
    nbformat.write(notebook, out)
    size = out.stat().st_size
    if size > MAX_OUTPUT_BYTES:
        raise SystemExit(f"{out.name}: {size} bytes stored, more than {MAX_OUTPUT_BYTES}; shrink its figures")
    print(f"{out.name}: {size / 1000:.0f} kB")
    return out


def main(names: list[str]) -> None:
    twins = sorted(NOTEBOOKS.glob("[0-9][0-9]_*.py"))
    if names:
        twins = [t for t in twins if any(n in t.name for n in names)]
    for twin in twins:
        build(twin)


if __name__ == "__main__":
    main(sys.argv[1:])
