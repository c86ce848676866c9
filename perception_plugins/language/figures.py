"""Figures for the language evidence: the objects × actions heat map."""
from __future__ import annotations

import io
from pathlib import Path
from typing import Sequence

from reasoner.fileio import atomic_write


def heatmap(matrix: Sequence[Sequence[float]], rows: Sequence[str], cols: Sequence[str], path: str | Path,
            title: str = "") -> Path:
    """Write a PNG heat map of ``matrix`` (rows × cols), each cell annotated with its arg-max mark."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    data = np.asarray(matrix, dtype=float)
    fig, ax = plt.subplots(figsize=(6.5, 13))
    im = ax.imshow(data, aspect="auto", cmap="viridis")
    ax.set_xticks(range(len(cols)), labels=list(cols), rotation=45, ha="right")
    ax.set_yticks(range(len(rows)), labels=list(rows), fontsize=8)
    for r, c in enumerate(data.argmax(axis=1)):
        ax.text(c, r, "●", ha="center", va="center", color="white", fontsize=6)
    fig.colorbar(im, ax=ax, fraction=0.04, label="P(action | object)")
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    return atomic_write(path, buffer.getvalue())
