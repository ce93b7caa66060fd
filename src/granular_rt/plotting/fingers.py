"""The size-invariance figure: front rise and finger wavelength in units of d versus time,
one line per grain size (``granular_rt.analysis.fingers``)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from .common import save_figure  # noqa: E402


def plot_size_invariance(inv: xr.Dataset, output: Path, group: str = "", dpi: int = 150) -> Path:
    """Two panels, front_rise_d(t) and wavelength_d(t), a colour per grain size."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    t_ms = inv["time"].values * 1e3
    order = np.argsort(inv["grain_diameter"].values)
    colours = plt.cm.plasma(np.linspace(0.05, 0.85, len(order)))
    for c, i in zip(colours, order, strict=True):
        label = f"d = {inv['grain_diameter'].values[i] * 1e6:.0f} um"
        axes[0].plot(t_ms, inv["front_rise_d"].values[i], "-", color=c, label=label)
        axes[1].plot(t_ms, inv["wavelength_d"].values[i], "-", color=c, label=label)
    axes[0].axhline(0, color="0.7", lw=0.8)
    axes[0].set_ylabel("front rise h_f(t) - h_f(0) [d]")
    axes[1].set_ylabel("finger wavelength 2 pi / <k> [d]")
    for ax in axes:
        ax.set_xlabel("t [ms]")
        ax.legend(fontsize=8)
    if group:
        fig.suptitle(f"{group}: size invariance in units of d")
    return save_figure(fig, output, dpi)
