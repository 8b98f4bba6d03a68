"""Colours and sizes the report's figures share."""

from __future__ import annotations

__all__ = ["STEP_COLOURS", "PNG_DPI", "PNG_WIDTH_IN", "PNG_FONT_PT"]

PNG_DPI = 110  # resolution of the PNGs [dots per inch]
PNG_WIDTH_IN = 8.0  # width of the PNGs [in]: 880 px, shown at about 800 px in the docs
PNG_FONT_PT = 10.0  # tick, label and legend font size [pt]: at least 9 pt at 800 px

STEP_COLOURS = ["#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
                 "#aec7e8", "#98df8a", "#c5b0d5", "#ffbb78", "#9edae5", "#c49c94", "#f7b6d2", "#dbdb8d"]
"""Step colours (matplotlib's tab10 and tab20 without the reds, which mark c^ = 1): one per step up to 17."""
