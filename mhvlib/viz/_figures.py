"""The one way the plotting functions get their figure (a private helper of mhvlib.viz)."""

from __future__ import annotations


def figure_for(ax, figsize: tuple[float, float]):
    """``(figure, axes)``: ``ax`` and its figure, or a new pyplot figure of ``figsize`` inches
    with one axes when ``ax`` is None."""
    if ax is None:
        import matplotlib.pyplot as plt

        return plt.subplots(figsize=figsize)
    return ax.figure, ax
