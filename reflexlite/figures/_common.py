"""Shared helpers for the figure functions."""

from __future__ import annotations


def new_figure(figsize):
    """A headless Figure (no pyplot state, safe without a display)."""
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained")


def subscript(name):
    """``"M_RQ"`` -> ``"$M_{RQ}$"``, the thesis's channel typography."""
    head, _, tail = name.partition("_")
    return f"${head}_{{{tail}}}$" if tail else name
