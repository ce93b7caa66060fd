"""Figures (matplotlib, Agg backend): snapshots of runs; spectra and master curves follow."""

from .snapshots import plot_snapshots

__all__ = ["plot_snapshots"]
