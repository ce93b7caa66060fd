"""Figures (matplotlib, Agg backend): snapshots of runs, the master curves and exponent
landscape of a group (``scaling``), the fingers across sizes (``fingers``)."""

from .snapshots import plot_snapshots

__all__ = ["plot_snapshots"]
