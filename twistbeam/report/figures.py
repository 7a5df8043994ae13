"""Shared plotting helpers: headless backend and atomic PNG saving."""

from __future__ import annotations

import io
from pathlib import Path

from twistbeam.io import atomic_write_bytes

FIGURE_SUFFIXES = (".png", ".svg", ".pdf")  # the formats save_figure writes, named by suffix


def save_figure(fig, path: str | Path, dpi: int = 130) -> Path:
    """Save a matplotlib figure atomically in the format its suffix names (PNG, SVG or PDF;
    PNG for any other suffix) and close it (if pyplot-managed)."""
    path = Path(path)
    suffix = path.suffix.lower()
    fmt = suffix[1:] if suffix in FIGURE_SUFFIXES else "png"
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=dpi, bbox_inches="tight")
    if fig.canvas.manager is not None:  # created by pyplot: release it
        import matplotlib.pyplot as plt

        plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())
    return path
