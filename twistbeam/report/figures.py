"""Shared plotting helpers: headless backend and atomic PNG saving."""

from __future__ import annotations

import io
from pathlib import Path

from twistbeam.io import atomic_write_bytes


def save_figure(fig, path: str | Path, dpi: int = 130) -> Path:
    """Save a matplotlib figure as PNG atomically and close it (if pyplot-managed)."""
    path = Path(path)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    if fig.canvas.manager is not None:  # created by pyplot: release it
        import matplotlib.pyplot as plt

        plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())
    return path
