"""A pack released over clear fluid: the grains and the pore fluid coupled (Python API).

What: grains are sedimented, the cell is turned over and the pack settled against the top
wall (docs/design.md, section 4); at t = 0 gravity points down and the pack is let go. The
pore fluid (air in config/example.yaml) must flow up through the pack for it to fall, so the
pack hangs from the top wall and grains detach from its lower boundary. ``--dry`` runs the
DEM alone: nothing holds the pack up and it falls as a block.

How: python examples/falling_pack.py [CONFIG.yaml] [-o results/example] [--dry]
Cost: about 20 s on this 2-core machine for config/example.yaml (~3,000 grains, ~1e5 steps).
Writes results/example/falling_pack.png (grains at four times) and prints timings.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402

from granular_rt.config import load_config  # noqa: E402
from granular_rt.model import coupling_from_config  # noqa: E402
from granular_rt.packing import prepare_pack  # noqa: E402

HERE = Path(__file__).resolve().parent


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("config", nargs="?", default=HERE.parent / "config" / "example.yaml")
    ap.add_argument("-o", "--output", type=Path, default=Path("results/example"))
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE")
    ap.add_argument("--dry", action="store_true", help="no pore fluid (the DEM alone)")
    args = ap.parse_args(argv)
    cfg = load_config(args.config, overrides=args.set)
    d = cfg.grains.diameter

    t0 = time.perf_counter()
    dem, info = prepare_pack(cfg)
    print(
        f"pack: {info.n_grains} grains, solid fraction {info.solid_fraction:.3f}, "
        f"k_n = {info.derived.normal_stiffness:.3g} N/m, dt = {info.derived.time_step:.3g} s, "
        f"settled in {info.settle_steps} "
        f"steps ({time.perf_counter() - t0:.1f} s)"
    )

    coupling = None if args.dry else coupling_from_config(cfg, dem, info.derived)
    n_frames = 4
    frames = [(0.0, dem.pos.copy())]
    steps_total = int(round(cfg.run.t_end / dem.dt))
    t0 = time.perf_counter()
    for k in range(1, n_frames):
        n = steps_total * k // (n_frames - 1) - dem.step_count
        if coupling is None:
            dem.step(n)
        else:
            coupling.advance(n)
        frames.append((dem.time, dem.pos.copy()))
    wall = time.perf_counter() - t0
    print(
        f"run: {dem.step_count} steps to t = {dem.time * 1e3:.2f} ms in {wall:.1f} s "
        f"({dem.n_grains * dem.step_count / wall / 1e6:.1f} million particle-steps/s), "
        f"max overlap {dem.max_overlap() / d:.4f} d"
    )
    if coupling is not None:
        p = coupling.pressure
        print(
            f"fluid ({cfg.fluid.name}): grid {coupling.grid.nx} x {coupling.grid.ny}, "
            f"{coupling.n_solves} solves (last interval {coupling.interval} steps: "
            f"{coupling.interval_reason}), {100 * coupling.solver_time / wall:.0f} % of "
            f"the wall time; pressure range {p.max() - p.min():.3g} Pa"
        )

    args.output.mkdir(parents=True, exist_ok=True)
    w, h = cfg.domain.width_d, cfg.domain.height_d
    fig, axes = plt.subplots(1, n_frames, figsize=(3.2 * n_frames, 3.2 * h / w + 0.6))
    for ax, (t, pos) in zip(axes, frames, strict=True):
        ax.add_collection(
            EllipseCollection(
                dem.diameter / d,
                dem.diameter / d,
                0.0,
                units="xy",
                offsets=pos / d,
                offset_transform=ax.transData,
                facecolors="white",
                edgecolors="none",
            )
        )
        ax.set_facecolor("black")
        ax.set_xlim(0, w)
        ax.set_ylim(0, h)
        ax.set_aspect("equal")
        ax.set_title(f"t = {t * 1e3:.1f} ms")
        ax.set_xlabel("x [d]")
    axes[0].set_ylabel("y [d]")
    fig.tight_layout()
    path = args.output / "falling_pack.png"
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")
    return np.asarray([f[1] for f in frames])


if __name__ == "__main__":
    main()
