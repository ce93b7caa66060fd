"""The same runs at two stiffnesses, side by side: the time step's paired validation.

Reads two analyses A and B of one point's seeds (``config/timestep/*.yaml``, e.g. once from
the reduced fields made with stiffer contacts, once from those at the defaults) and
compares what the science reads off them: each seed's front (the band filled, the front's
end and why, its highest rise), the finger wavelength lambda / d and the front rise / d of
the seeds' mean spectra at a few times, and the exponents with their errors; each
exponent's difference is given in units of the two statistical errors combined,
sqrt(s_A^2 + s_B^2).

    python benchmarks/paired_stiffness.py results/timestep/stiff/paper_periodic \\
        results/timestep/default/paper_periodic [--times 0.05 0.1 0.15] \\
        [--runs data/paper/paper_periodic data/timestep/paper_periodic] [--labels A B]

(``--runs``: the two folders of reduced fields, for each run's k_n and dt.)

Cost: seconds. Prints a JSON line last.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

import numpy as np
from machine import machine_info  # (benchmarks/machine.py)

EXPONENTS = ("zeta", "z", "beta", "zeta_s", "kappa")


def _rows(path: Path) -> list[dict]:
    with open(path) as f:
        return list(csv.DictReader(f))


def read(out: Path, times: list[float]) -> dict:
    """What one analysis says: fronts per seed, lambda / d and rise / d at ``times``, the
    exponents of its group ``air``."""
    import xarray as xr

    from granular_rt.analysis.fingers import finger_wavelength, front_rise

    fronts = sorted(_rows(out / "tables" / "fronts.csv"), key=lambda r: int(r["seed"]))
    (spectra,) = sorted((out / "spectra").glob("*.nc"))
    with xr.open_dataset(spectra) as s:
        d = float(s.attrs["grain_diameter"])
        lam = finger_wavelength(s) / d
        rise = front_rise(s) / d
        at = {
            t: (float(lam.sel(time=t, method="nearest")), float(rise.sel(time=t, method="nearest")))
            for t in times
        }
    (row,) = [r for r in _rows(out / "tables" / "exponents.csv") if r["group"] == "air"]
    exps = {x: tuple(float(row[k]) for k in (x, f"{x}_stat", f"{x}_sys")) for x in EXPONENTS}
    return {
        "band_filled": [float(r["band_filled_s"]) for r in fronts],
        "front_ends": [float(r["front_ends_s"]) for r in fronts],
        "why": [r["reason"] for r in fronts],
        "highest_rise": [float(r["highest_rise_d"]) for r in fronts],
        "wavelength_rise": at,
        "exponents": exps,
        "t_window": (float(row["t_window_lo"]), float(row["t_window_hi"])),
    }


def stiffness(folder: Path, diameter_um: int = 140) -> list[tuple[float, float]]:
    """(k_n [N/m], dt [s]) of each seed's reduced field in ``folder`` (k_n from the file, or
    derived from its configuration where it was written before k_n was recorded)."""
    import xarray as xr

    from granular_rt.config import load_config
    from granular_rt.model import derive

    out = []
    for path in sorted(folder.glob(f"fluid~*_diameter~{diameter_um}_seed~*.nc")):
        with xr.open_dataset(path) as ds:
            a = ds.attrs
            k_n = a.get("normal_stiffness")
            if k_n is None:
                k_n = derive(load_config(json.loads(a["config_json"]))).normal_stiffness
            out.append((float(k_n), float(a["dem_time_step"])))
    return out


def _list(values, fmt="{:.3g}") -> str:
    return ", ".join(fmt.format(v) for v in values)


def _value(v, s, y) -> str:
    return "undetermined" if math.isnan(v) else f"{v:.3f} +- {s:.2g} +- {y:.2g}"


def table(a_side: dict, b_side: dict, labels=("A", "B")) -> str:
    a_, b_ = labels
    lines = [f"| | {a_} | {b_} | B - A |", "| --- | --- | --- | --- |"]
    if "stiffness" in a_side:
        a, b = a_side["stiffness"], b_side["stiffness"]
        lines.append(
            "| k_n [N/m], dt [us], each seed | "
            + "; ".join(f"{k:.3g}, {dt * 1e6:.3g}" for k, dt in a)
            + " | "
            + "; ".join(f"{k:.3g}, {dt * 1e6:.3g}" for k, dt in b)
            + f" | dt x {np.mean([y[1] for y in b]) / np.mean([x[1] for x in a]):.2f} |"
        )
    for key, label in (
        ("band_filled", "band filled, each seed [s]"),
        ("front_ends", "front ends, each seed [s]"),
        ("highest_rise", "highest rise, each seed [d]"),
    ):
        a, b = np.array(a_side[key]), np.array(b_side[key])
        lines.append(f"| {label} | {_list(a)} | {_list(b)} | mean {np.mean(b - a):+.3g} |")
    lines.append(f"| why | {', '.join(a_side['why'])} | {', '.join(b_side['why'])} | |")
    for t in a_side["wavelength_rise"]:
        (la, ra), (lb, rb) = a_side["wavelength_rise"][t], b_side["wavelength_rise"][t]
        lines.append(
            f"| lambda / d, rise / d at {t:g} s (seeds' mean spectrum) | {la:.1f}, {ra:.1f} | "
            f"{lb:.1f}, {rb:.1f} | {lb - la:+.1f}, {rb - ra:+.1f} |"
        )
    for x in EXPONENTS:
        (a, sa, ya), (b, sb, yb) = a_side["exponents"][x], b_side["exponents"][x]
        if math.isnan(a) or math.isnan(b):
            lines.append(f"| {x} | {_value(a, sa, ya)} | {_value(b, sb, yb)} | |")
            continue
        combined = math.hypot(sa, sb)
        lines.append(
            f"| {x} | {a:.3f} +- {sa:.2g} +- {ya:.2g} | {b:.3f} +- {sb:.2g} +- {yb:.2g} | "
            f"{b - a:+.3f} ({(b - a) / combined:+.2f} combined stat. errors) |"
        )
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("a_side", type=Path, metavar="A")
    ap.add_argument("b_side", type=Path, metavar="B")
    ap.add_argument("--times", type=float, nargs="+", default=[0.05, 0.1, 0.15])
    ap.add_argument("--runs", type=Path, nargs=2, metavar=("RUNS_A", "RUNS_B"))
    ap.add_argument("--labels", nargs=2, default=["A", "B"], metavar=("A", "B"))
    args = ap.parse_args()
    a_side, b_side = read(args.a_side, args.times), read(args.b_side, args.times)
    if args.runs:
        a_side["stiffness"], b_side["stiffness"] = (stiffness(p) for p in args.runs)
    print(table(a_side, b_side, args.labels))
    print(
        json.dumps(
            {
                "benchmark": "paired_stiffness",
                "a": str(args.a_side),
                "b": str(args.b_side),
                "labels": args.labels,
                "results": {"a": a_side, "b": b_side},
                "machine": machine_info(1),
            },
            default=str,
        )
    )


if __name__ == "__main__":
    main()
