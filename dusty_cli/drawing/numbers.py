"""Numbers as drawing text, the one way SVG, DOT and the charts write them."""

from __future__ import annotations


def number_text(value: float, decimals: int = 2) -> str:
    """``value`` with at most ``decimals`` decimals, no trailing zeros and never '-0': 12.5, 3, 0.25."""
    text = f"{value:.{decimals}f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text
