"""Writing a figure: as a PNG file (:func:`save`) or as PNG bytes (:func:`figure_png`)."""

from __future__ import annotations

import io
from pathlib import Path

from matplotlib.figure import Figure


def save(fig: Figure, path: str | Path, dpi: int = 150) -> Path:
    """Write ``fig`` as PNG (parent folders created)."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=dpi)
    return out


def figure_png(fig: Figure, dpi: int = 110) -> bytes:
    """``fig`` as PNG bytes."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()
