"""Notebook set-up shared by notebooks/: small inline figures, stored as JPEG.

Rendered scenes (checkered floors, gradients) compress badly as PNG; JPEG keeps the
stored outputs of a notebook near a hundred kilobytes, which nbval and git prefer.
"""

from __future__ import annotations

import matplotlib.pyplot as plt


def setup_notebook(dpi: int = 55) -> None:
    plt.rcParams["figure.dpi"] = dpi
    try:
        from IPython import get_ipython
    except ImportError:  # not in IPython
        return
    shell = get_ipython()
    if shell is not None:
        shell.run_line_magic("config", "InlineBackend.figure_formats = ['jpeg']")
        shell.run_line_magic("config", "InlineBackend.print_figure_kwargs = {'pil_kwargs': {'quality': 70}}")
