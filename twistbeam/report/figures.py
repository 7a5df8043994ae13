"""Shared plotting helpers: headless backend and atomic PNG saving."""

from __future__ import annotations

from twistbeam.io import FIGURE_SUFFIXES, save_figure

__all__ = ["FIGURE_SUFFIXES", "save_figure"]
