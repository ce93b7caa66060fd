"""Cost of the analysis chain: profiles + spectra + scaling.

100 synthetic runs (4 grain sizes x 25 seeds) of 200 times each, on fields 1024 cells wide
and 64 tall: a pack with a Family-Vicsek surrogate band under a moving front. Each run's
fields go through the front and profile extraction, each size's 25 runs are averaged into
one spectra set, and the 4 sizes form one group for the scaling fit (100 bootstrap
resamples). Field generation is excluded from the timing.

    python benchmarks/analysis.py [--runs-per-size 25] [--times 200] [--width 1024]

Cost: about a minute. Prints a JSON line last.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
import xarray as xr


def synthetic_fields(rng, d, times, width, height=64, front0=40.0):
    """fields.nc-like dataset: pack above a front that rises 5 d over the run, the band under
    it carrying a Family-Vicsek surrogate profile."""
    from granular_rt import testing

    prof = testing.family_vicsek_surrogate(
        rng, [d], times, n_points=width, n_replicates=1, amplitude=1e-5
    )[0].density_profile.values
    y = np.arange(height) + 0.5  # [d]
    sf = np.empty((times.size, height, width), dtype=np.float32)
    for i in range(times.size):
        front = front0 + 5.0 * i / times.size
        col = np.where(y >= front, 0.8, 0.02)[:, None] * np.ones(width)
        band = (y < front) & (y >= front - 10)
        col[band] = np.clip(prof[i] - 0.5 + 0.2, 0, 1)[None, :]
        sf[i] = col
    return xr.Dataset(
        {"solid_fraction": (("time", "y", "x"), sf)},
        coords={"time": times, "y": y * d, "x": (np.arange(width) + 0.5) * d},
        attrs={"grain_diameter": d, "periodic_x": 0},
    )


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs-per-size", type=int, default=25)
    ap.add_argument("--times", type=int, default=200)
    ap.add_argument("--width", type=int, default=1024)
    ap.add_argument("--n-boot", type=int, default=100)
    args = ap.parse_args(argv)
    from granular_rt.analysis.profiles import profiles_from_fields
    from granular_rt.analysis.scaling import fit_group
    from granular_rt.analysis.spectra import spectra_dataset

    rng = np.random.default_rng(0)
    sizes = (80e-6, 140e-6, 210e-6, 570e-6)
    times = np.geomspace(0.02, 1.0, args.times)
    t_prof = t_spec = 0.0
    spectra = []
    for d in sizes:
        profiles = []
        for _ in range(args.runs_per_size):
            fields = synthetic_fields(rng, d, times, args.width)
            t0 = time.perf_counter()
            profiles.append(profiles_from_fields(fields))
            t_prof += time.perf_counter() - t0
        t0 = time.perf_counter()
        spectra.append(spectra_dataset(profiles))
        t_spec += time.perf_counter() - t0
    t0 = time.perf_counter()
    res = fit_group(spectra, n_boot=args.n_boot)
    t_scal = time.perf_counter() - t0
    total = t_prof + t_spec + t_scal
    print(
        f"{len(sizes) * args.runs_per_size} runs x {args.times} times x {args.width} "
        f"points: profiles {t_prof:.1f} s, spectra {t_spec:.1f} s, scaling {t_scal:.1f} s "
        f"({args.n_boot} bootstrap resamples), total {total:.1f} s; "
        + "; ".join(f"{k} = {res.exponent(k).text()}" for k in ("zeta", "z", "beta")),
        file=sys.stderr,
    )
    sys.path.insert(0, str(Path(__file__).parent))
    from machine import machine_info

    out = {
        "runs": len(sizes) * args.runs_per_size,
        "times": args.times,
        "points": args.width,
        "profiles_seconds": round(t_prof, 2),
        "spectra_seconds": round(t_spec, 2),
        "scaling_seconds": round(t_scal, 2),
        "total_seconds": round(total, 2),
        "n_boot": args.n_boot,
        **{k: res.exponent(k).value for k in ("zeta", "z", "beta")},
        **machine_info(threads=1),
    }
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
