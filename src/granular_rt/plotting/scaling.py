"""Spectra and the Family-Vicsek master curve of a group (like the paper's spectra and
Family-Vicsek figures): raw spectra, spectra in units of d, and the collapse with its fitted
asymptotes; a colour per time, a line style per file (grain size)."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..analysis.scaling import ScalingResult, binned_group  # noqa: E402
from .common import save_figure  # noqa: E402

__all__ = ["plot_scaling"]

STYLES = ["-", "--", ":", "-."]


def plot_scaling(spectra, result: ScalingResult, output: Path, group: str = "",
                 dpi: int = 150) -> Path:
    output = Path(output)
    curves = binned_group(spectra)
    t_all = np.array(sorted({c.time for c in curves}))
    cmap = plt.get_cmap("viridis")
    colour = {t: cmap(i / max(len(t_all) - 1, 1)) for i, t in enumerate(t_all)}
    a = 1.0 + 2.0 * result.zeta
    fig, axes = plt.subplots(1, 4, figsize=(18, 4.4), constrained_layout=True)
    for c in curves:
        ls = STYLES[c.file % len(STYLES)]
        m = (c.dk <= c.k_hi) & (c.power > 0)
        k = c.dk[m] / c.d
        axes[0].loglog(k, c.power[m], ls, color=colour[c.time], lw=1)
        axes[1].loglog(c.dk[m], c.power[m] / c.d, ls, color=colour[c.time], lw=1)
        x = c.dk[m] * (c.time / result.tau) ** (1.0 / result.z)
        axes[2].loglog(x, c.power[m] / c.d * c.dk[m] ** a, ls, color=colour[c.time], lw=1)
        dk, zeta_eff = local_zeta(c.dk[m], c.power[m])
        axes[3].semilogx(dk, zeta_eff, ls, color=colour[c.time], lw=1)
    for ax in (axes[0], axes[1], axes[3]):
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    axes[0].set_xlabel("k [rad/m]")
    axes[0].set_ylabel("S(k, t) [m]")
    axes[0].set_title("spectra")
    axes[1].set_xlabel("d k")
    axes[1].set_ylabel("S / d")
    axes[1].set_title("in units of d")
    # asymptotes of the master curve: flat (high X) and X^(1+2 zeta) (low X), meeting at 1
    xs = np.array([c.dk[0] * (c.time / result.tau) ** (1 / result.z) for c in curves])
    level = result.extras.get("master_level", 1.0)
    big = np.array([c.dk[-1] * (c.time / result.tau) ** (1 / result.z) for c in curves])
    lo, hi = xs[(xs > 0) & np.isfinite(xs)], big[(big > 0) & np.isfinite(big)]
    if lo.size and hi.size and hi.max() > lo.min():  # over the data only
        xx = np.geomspace(lo.min(), hi.max(), 100)
        axes[2].loglog(xx, level * np.minimum(xx**a, 1.0), "k-", lw=2,
                       alpha=0.5, label=f"asymptotes: X^{a:.2f} and flat")
        axes[2].legend(fontsize=8)
    axes[2].set_xlabel("X = d k (t / tau)^(1/z)")
    axes[2].set_ylabel("S (d k)^(1+2 zeta) / d")
    axes[2].set_title(f"zeta = {result.zeta:.3f} +- {result.zeta_err:.3f}, z = "
                      f"{result.z:.3f} +- {result.z_err:.3f}\ntau = {result.tau:.3g} s, "
                      f"quality {result.collapse_quality:.3g}", fontsize=9)
    # the local exponent: where it is flat, S is a power law; the fit window shaded
    axes[3].axhline(result.zeta, color="k", lw=1.5, alpha=0.6,
                    label=f"fit: zeta = {result.zeta:.2f}")
    if np.isfinite(result.zeta_err):
        axes[3].axhspan(result.zeta - result.zeta_err, result.zeta + result.zeta_err,
                        color="k", alpha=0.1)
    window = _window(result.k_window)
    if window is not None:
        axes[3].axvspan(*window, color="tab:orange", alpha=0.12, label="fit window")
    axes[3].set_ylim(-0.5, 2.0)
    axes[3].set_xlabel("d k")
    axes[3].set_ylabel("local zeta = -(dlnS/dlnk + 1) / 2")
    axes[3].set_title("local exponent (3 bins)")
    axes[3].legend(fontsize=8)
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(t_all.min(), t_all.max()))
    fig.colorbar(sm, ax=axes, label="t [s]", shrink=0.85)
    if group:
        fig.suptitle(group)
    return save_figure(fig, output, dpi)


def local_zeta(dk: np.ndarray, power: np.ndarray, width: int = 3):
    """(bin centres, -(slope + 1) / 2) with the log-log slope of S fitted over ``width``
    neighbouring bins: the exponent zeta of S ~ k^-(1+2 zeta) at each scale."""
    lk, ls = np.log(dk), np.log(power)
    half = width // 2
    centres, out = [], []
    for i in range(half, lk.size - half):
        sl = np.polyfit(lk[i - half:i + half + 1], ls[i - half:i + half + 1], 1)[0]
        centres.append(dk[i])
        out.append(-(sl + 1.0) / 2.0)
    return np.array(centres), np.array(out)


def _window(text: str):
    """(lo, hi) from a table's 'dk in [lo, hi]' (None if it does not parse)."""
    try:
        lo, hi = text.split("[", 1)[1].split("]", 1)[0].split(",")
        return float(lo), float(hi)
    except (IndexError, ValueError):
        return None
