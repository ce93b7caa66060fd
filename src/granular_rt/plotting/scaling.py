"""The Family-Vicsek figure of a group (like the paper's spectra and Family-Vicsek figures),
eight panels: raw spectra; spectra in units of d; the collapse at the best (zeta, z) with
its asymptotes; the local exponent against the scaled wavenumber, with the plateau if there
is one; the collapse quality's landscape over (zeta, z) with the consistent region and the
tested exponents; sigma(t) with the beta fit; kappa in bands of X with its verdict; the
exponents against the band under the front (the observable's dependence). A colour per
time, a line style per file (grain size); the title says which exponents are determined,
and why not."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..analysis.binning import alive_mask, binned_group, replicate_mean  # noqa: E402
from ..analysis.local_exponent import local_zeta  # noqa: E402
from ..analysis.results import ScalingResult, error_text  # noqa: E402
from .common import save_figure  # noqa: E402

__all__ = ["plot_scaling"]

STYLES = ["-", "--", ":", "-."]


def _short(e, name: str) -> str:
    if not e.determined:
        return f"{name} undetermined"
    return f"{name} = {e.value:.3f} +- {error_text(e.stat)} (stat) +- {error_text(e.sys)} (sys)"


def plot_scaling(
    spectra, result: ScalingResult, output: Path, group: str = "", dpi: int = 150
) -> Path:
    output = Path(output)
    curves = binned_group(spectra)
    t_all = np.array(sorted({c.time for c in curves}))
    cmap = plt.get_cmap("viridis")
    colour = {t: cmap(i / max(len(t_all) - 1, 1)) for i, t in enumerate(t_all)}
    # the collapse is drawn at the best point even where an exponent is undetermined
    zeta = result.zeta.value if result.zeta.determined else _best(result)[0]
    z = result.z.value if result.z.determined else _best(result)[1]
    tau = result.tau.value if result.tau.determined else 1.0
    a = 1.0 + 2.0 * zeta
    fig, ax = plt.subplots(2, 4, figsize=(22, 9.5), constrained_layout=True)
    ax = ax.ravel()
    for c in curves:
        ls = STYLES[c.file % len(STYLES)]
        m = c.below_cut() & np.isfinite(c.log_power)
        k, p = c.dk[m], c.power[m]
        col = colour[c.time]
        ax[0].loglog(k / c.d, p, ls, color=col, lw=1)
        ax[1].loglog(k, p / c.d, ls, color=col, lw=1)
        x = k * (c.time / tau) ** (1.0 / z)
        ax[2].loglog(x, p / c.d * k**a, ls, color=col, lw=1)
        dk, zl = local_zeta(k, p)
        xl = dk * (c.time / tau) ** (1.0 / z) if result.plateau.scaled else dk
        ax[3].semilogx(xl, zl, ls, color=col, lw=0.8, alpha=0.6)
    for i in (0, 1, 3):
        ax[i].xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax[0].set(xlabel="k [rad/m]", ylabel="S(k, t) [m]", title="spectra")
    ax[1].set(xlabel="d k", ylabel="S / d", title="in units of d")
    level = result.master_level
    xs = np.concatenate([c.dk[c.below_cut()] * (c.time / tau) ** (1 / z) for c in curves])
    if math.isfinite(level) and xs.size:
        xx = np.geomspace(xs.min(), xs.max(), 100)
        ax[2].loglog(
            xx,
            level * np.minimum(xx**a, 1.0),
            "k-",
            lw=2,
            alpha=0.4,
            label=f"X^{a:.2f} and flat (guides)",
        )
        ax[2].legend(fontsize=8)
    ax[2].set(
        xlabel="X = d k (t / tau)^(1/z)"
        if result.tau.determined
        else "X = d k t^(1/z) (tau undetermined)",
        ylabel="S (d k)^(1+2 zeta) / d",
    )
    ax[2].set_title(
        f"collapse at zeta = {zeta:.3f}, z = {z:.3f}, quality {result.collapse_quality:.3g}",
        fontsize=9,
    )
    _local(ax[3], result)
    _landscape(ax[4], result)
    _sigma(ax[5], spectra, result, colour)
    _kappa_x(ax[6], result)
    _dependence(ax[7], result)
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(t_all.min(), t_all.max()))
    fig.colorbar(sm, ax=ax[:3], label="t [s]", shrink=0.8)
    lines = [", ".join(_short(result.exponent(k), k) for k in ("zeta", "z", "gamma", "beta"))]
    for t in result.tests.values():
        lines.append(f"{t.name} ({t.zeta:g}, {t.z:g}, {t.beta:g}): {t.verdict}")
    why = [
        f"{k}: {result.exponent(k).status}"
        for k in ("zeta", "z", "beta")
        if not result.exponent(k).determined
    ]
    if why:
        lines.append(textwrap.fill("; ".join(why), 150))
    fig.suptitle(((group + ": ") if group else "") + "\n".join(lines), fontsize=10)
    return save_figure(fig, output, dpi)


def _kappa_x(ax, result: ScalingResult) -> None:
    p = result.kappa_x
    m = np.isfinite(p.value) if p is not None else np.zeros(0, bool)
    if not m.any():
        ax.text(0.5, 0.5, "kappa(X): no band", transform=ax.transAxes, ha="center")
        ax.set_axis_off()
        return
    err = np.where(np.isfinite(p.error), p.error, 0.0)
    ax.errorbar(p.centres[m], p.value[m], yerr=err[m], fmt="ko", capsize=3, label="kappa(X)")
    for lo, hi in zip(p.edges[:-1][m], p.edges[1:][m], strict=True):
        ax.axvspan(lo, hi, color="0.9" if lo < 3 else "white", zorder=0)
    ax.axhline(0.0, color="tab:green", lw=1, label="Family-Vicsek above the peak")
    ax.set_xscale("log")
    ax.set(xlabel="X = d k (t / tau)^(1/z)", ylabel="kappa: S ~ t^kappa at fixed k")
    ax.set_title(textwrap.fill(f"{p.verdict}: {p.reason}", 60), fontsize=8)
    ax.legend(fontsize=8)


def _dependence(ax, result: ScalingResult) -> None:
    """The exponents at each band height (and analysis cell), statistical errors as bars
    and the total as a lighter bar: a dependence, not part of the error."""
    rows = [("nominal", _setting(result.dependence_label), result)] + [
        (choice, _setting(label), r) for choice, label, r in result.dependence
    ]
    if len(rows) < 2:
        ax.text(0.5, 0.5, "no other band or cell", transform=ax.transAxes, ha="center")
        ax.set_axis_off()
        return
    bands = sorted({b for _, (b, _), _ in rows if math.isfinite(b)})
    if not bands:
        ax.set_axis_off()
        return
    nominal_cell = rows[0][1][1]
    for key, colour, shift in (
        ("zeta", "tab:blue", -0.04),
        ("z", "tab:red", 0.0),
        ("beta", "tab:green", 0.04),
    ):
        for choice, (band, cell), r in rows:
            e = r.exponent(key)
            if not e.determined or not math.isfinite(band):
                continue
            x = band * (1 + shift)
            other_cell = math.isfinite(cell) and not math.isclose(cell, nominal_cell)
            marker = "s" if other_cell else ("o" if choice == "nominal" else "D")
            tot = e.error if math.isfinite(e.error) else 0.0
            ax.errorbar(x, e.value, yerr=tot, fmt="none", ecolor=colour, alpha=0.3, lw=4)
            ax.errorbar(
                x,
                e.value,
                yerr=e.stat if math.isfinite(e.stat) else 0.0,
                fmt=marker,
                color=colour,
                mfc="none" if other_cell else colour,
                capsize=3,
            )
        ax.plot([], [], "o", color=colour, label=key)
    ax.plot([], [], "s", color="k", mfc="none", label="another cell (same band)")
    ax.set_xscale("log")
    ax.set_xticks(bands)
    ax.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set(
        xlabel="band under the front [d]",
        ylabel="exponent",
        title="against the band (bars: stat; shade: total)",
    )
    ax.legend(fontsize=8)


def _setting(label: str) -> tuple[float, float]:
    """(band [d], cell [d]) from a label "band 10 d, cell 1 d" (NaN where absent)."""
    band = cell = math.nan
    for part in label.split(","):
        words = part.split()
        if len(words) == 3 and words[0] == "band":
            band = float(words[1])
        elif len(words) == 3 and words[0] == "cell":
            cell = float(words[1])
    return band, cell


def _best(result: ScalingResult):
    g = result.landscape
    i, j = np.unravel_index(int(np.argmin(g.q)), g.q.shape)
    return float(g.zeta[i]), float(g.z[j])


def _local(ax, result: ScalingResult) -> None:
    p = result.plateau
    if p.x.size:
        ax.semilogx(p.x, p.zeta, "k-", lw=2.5, label="mean over curves")
    if p.found:
        ax.axvspan(
            p.x_lo,
            p.x_hi,
            color="tab:orange",
            alpha=0.2,
            label=f"plateau {p.value:.3f} ({p.decades:.2g} decade)",
        )
        ax.axhline(p.value, color="tab:orange", lw=1)
    else:
        ax.text(0.02, 0.02, "no plateau", transform=ax.transAxes, fontsize=9)
    if result.zeta.determined:
        ax.axhline(
            result.zeta.value,
            color="k",
            ls="--",
            lw=1,
            label=f"collapse zeta {result.zeta.value:.3f}",
        )
    ax.set_ylim(-0.5, 2.0)
    ax.set(
        xlabel="X = d k (t / tau)^(1/z)" if p.scaled else "d k",
        ylabel="local zeta = -(dlnS/dlnk + 1) / 2",
        title="local exponent (3 bins)",
    )
    ax.legend(fontsize=8)


def _landscape(ax, result: ScalingResult) -> None:
    g = result.landscape
    if g is None:
        ax.set_axis_off()
        return
    q = np.where(np.isfinite(g.q), g.q, np.nan)
    q_min = np.nanmin(q)
    ratio = np.log10(q / q_min)
    mesh = ax.pcolormesh(
        g.z, g.zeta, np.clip(ratio, 0, 1), cmap="viridis_r", shading="auto", vmin=0, vmax=1
    )
    ax.set_xscale("log")
    ax.xaxis.set_major_locator(matplotlib.ticker.LogLocator(subs=(1, 1.5, 2, 3, 5, 7)))
    ax.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    near = np.argwhere(np.nan_to_num(ratio, nan=9) <= np.log10(3))  # within 3x the minimum
    if near.size:
        i0, j0 = near.min(axis=0)
        i1, j1 = near.max(axis=0)
        ax.set_ylim(g.zeta[max(i0 - 2, 0)], g.zeta[min(i1 + 2, g.zeta.size - 1)])
        ax.set_xlim(g.z[max(j0 - 2, 0)], g.z[min(j1 + 2, g.z.size - 1)])
    if math.isfinite(result.threshold):
        for land in (g, result.zoom):  # the zoom resolves a small region
            if land is not None:
                ax.contour(
                    land.z,
                    land.zeta,
                    land.q - q_min,
                    levels=[result.threshold],
                    colors="tab:red",
                    linewidths=1.5,
                )
        ax.plot([], [], color="tab:red", label="95 % region")
    ax.figure.colorbar(mesh, ax=ax, label="log10(quality / minimum)", shrink=0.8)
    bz, bzeta = _best(result)[1], _best(result)[0]
    if result.zeta.determined and result.z.determined:
        bz, bzeta = result.z.value, result.zeta.value
    ax.plot(bz, bzeta, "r+", ms=12, label="best")
    for t in result.tests.values():
        ax.plot(t.z, t.zeta, "o", mfc="none", mec="tab:blue", ms=9, label=t.name)
    ax.set(xlabel="z", ylabel="zeta", title="collapse quality over (zeta, z)")
    ax.legend(fontsize=8)


def _sigma(ax, spectra, result: ScalingResult, colour) -> None:
    for f, ds in enumerate(spectra):
        t = ds["time"].values
        s = np.sqrt(replicate_mean(ds["replicate_variance"].values, alive_mask(ds))[0])
        with np.errstate(invalid="ignore"):
            m = (t > 0) & (s > 0)
        ax.loglog(
            t[m],
            s[m],
            STYLES[f % len(STYLES)],
            color="k",
            lw=1,
            label=f"d = {float(ds.attrs['grain_diameter']) * 1e6:.0f} um",
        )
    lo, hi = result.beta_window
    if math.isfinite(lo) and math.isfinite(hi):
        ax.axvspan(lo, hi, color="tab:orange", alpha=0.15, label="beta's window")
    title = (
        _short(result.beta, "beta")
        if result.beta.determined
        else f"beta undetermined: {result.beta.status}"
    )
    ax.set(xlabel="t [s]", ylabel="sigma(t)")
    # labels at 1, 2 and 5 times the powers of ten, as plain numbers: over less than a decade
    # matplotlib labels every minor tick in powers of ten, and they overlap
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(matplotlib.ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
        axis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
        axis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_title(textwrap.fill(title, 60), fontsize=9)
    ax.legend(fontsize=8)
