"""A synthetic interface's exponents: the analysis measured on a known answer (Python API).

What: Gaussian profiles with a Family-Vicsek spectrum of known exponents (zeta 0.75, z 1,
beta 0.75, the paper's), at three grain sizes that collapse in units of d, several
replicates each (granular_rt.testing); their spectra (the replicate average per size); the
group's exponents, each with its statistical and systematic error, and the test of the true
values against the collapse. ``--peaked`` makes the scaling function peak at the crossover,
as the fingers' spectra do.

How: python examples/synthetic_exponents.py [--peaked] [--boot 40] [--points 1024]
Cost: about 10 s on the project's 2-core machine (numba compiling included).
Prints the table of the exponents against the truth.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import granular_rt as grt
from granular_rt import testing

SIZES = (80e-6, 210e-6, 570e-6)  # grain diameters [m]
TIMES = np.geomspace(0.02, 1.0, 12)  # [s]
TRUTH = {"zeta": 0.75, "z": 1.0, "beta": 0.75}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--peaked", action="store_true", help="S ~ k^2 below the crossover")
    ap.add_argument("--boot", type=int, default=40, help="bootstrap resamples")
    ap.add_argument("--points", type=int, default=1024, help="cells of a profile")
    ap.add_argument("--replicates", type=int, default=6)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    rng = np.random.default_rng(13)
    group = []
    for d in SIZES:  # one point of a sweep per size: its replicates' spectra
        profiles = testing.family_vicsek_surrogate(
            rng, [d], TIMES, n_points=args.points, n_replicates=args.replicates,
            low_k_exponent=2.0 if args.peaked else 0.0,
        )  # fmt: skip
        group.append(grt.spectra_dataset(profiles))
    truth = (TRUTH["zeta"], TRUTH["z"], TRUTH["beta"])
    result = grt.fit_group(group, n_boot=args.boot, references={"truth": truth})
    print(f"{'':8} {'measured':>28} {'truth':>6}")
    for name in ("zeta", "z", "beta"):
        e = result.exponent(name)
        measured = f"{e.value:.3f} +- {e.stat:.3f} +- {e.sys:.3f}" if e.determined else e.status
        print(f"{name:8} {measured:>28} {TRUTH[name]:6.2f}")
    print(f"test of the truth: {result.tests['truth'].verdict}")
    print(f"{time.perf_counter() - t0:.1f} s")
    return result


if __name__ == "__main__":
    main()
