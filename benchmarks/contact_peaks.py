"""How fast contacts close and how deep they get in real runs: what the time step is chosen from.

Every record of a run's ``fields.nc`` holds, since the previous record, the largest overlap
over every step (``peak_overlap`` [d]) and the largest normal approach speed of the
grain-grain and grain-wall contacts that closed (``peak_impact_speed``,
``peak_wall_impact_speed`` [m/s]). This script runs the study's cases (cells 100 d wide
and 245 d high with a 125 d pack, as the paper's cells but narrower; walled, periodic and
between the plates of a Hele-Shaw cell; air at 80, 140 and 570 um, glass in the three
liquids) and tabulates each run against free fall across the clear gap,
v_ff = sqrt(2 g (H - h_p)), the speed the default stiffness is made for
(``docs/dem.md``).

    python benchmarks/contact_peaks.py run air140_walled liq900 ... [--out results/timestep]
    python benchmarks/contact_peaks.py table results/timestep/* [other run directories]

Cost: a case is 10-40 min of one core (``run``); ``table`` takes seconds. Prints a JSON line
last.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
from machine import machine_info  # (benchmarks/machine.py)

ROOT = Path(__file__).resolve().parents[1]
CELL = {
    "domain.width_d": 100,
    "domain.height_d": 245,
    "domain.pack_height_d": 125,
    "output.field_interval": 0.005,
    "output.analysis_cell": 1,
    "numerics.threads": 1,
}
AIR = {
    "fluid.name": "air",
    "fluid.compressible": True,
    "fluid.viscosity_mPa_s": 0.018,
    "fluid.density": 1.2,
    "grains.density": 1050,
}
LIQUID = {
    "fluid.name": "liquid",
    "fluid.compressible": False,
    "fluid.density": 1000,
    "grains.density": 2500,
    "grains.diameter_um": 140,
    "numerics.coupling_predictor": "trend",
    "numerics.coupling_max_force_change": 0.003,
}
PLATES = {
    "plates.friction": 0.16,
    "plates.redirection": 0.5,
    "plates.gap_flow": True,
    "plates.gap_d": 7.14,
}
CASES = {
    "air140_walled": {**AIR, "grains.diameter_um": 140, "run.t_end": 0.3},
    "air140_periodic": {**AIR, "grains.diameter_um": 140, "run.t_end": 0.3,
                        "domain.periodic_x": True},
    "air140_plates": {**AIR, "grains.diameter_um": 140, "run.t_end": 0.3, **PLATES},
    "air80_walled": {**AIR, "grains.diameter_um": 80, "run.t_end": 0.3},
    "air570_walled": {**AIR, "grains.diameter_um": 570, "run.t_end": 0.3},
    "liq018": {**LIQUID, "fluid.viscosity_mPa_s": 0.018, "run.t_end": 0.2},
    "liq073": {**LIQUID, "fluid.viscosity_mPa_s": 0.073, "run.t_end": 0.25},
    "liq900": {**LIQUID, "fluid.viscosity_mPa_s": 0.9, "run.t_end": 0.48,
               "output.field_interval": 0.02, "contact.impact_speed": 0.1},
}  # fmt: skip


def run_case(name: str, out: Path) -> Path:
    """Simulate one case into ``out/name`` (skipped if complete); returns its fields.nc."""
    run_dir = out / name
    if (run_dir / "fields.nc").exists():
        return run_dir / "fields.nc"
    sets = [f"--set={k}={v}" for k, v in {**CELL, **CASES[name]}.items()]
    cmd = ["grt", "simulate", str(ROOT / "config" / "example.yaml"), *sets, "-o", str(run_dir)]
    subprocess.run([*cmd, "-q"], check=True)
    return run_dir / "fields.nc"


def peaks(run_dir: Path) -> dict:
    """One run's peaks over its whole length, against free fall across its clear gap."""
    import xarray as xr

    from granular_rt.config import load_config

    cfg = load_config(run_dir / "config.yaml")
    path = run_dir / "fields.nc"
    if not path.exists():
        path = run_dir / "fields.nc.part"
    with xr.open_dataset(path) as ds:
        if "peak_overlap" not in ds:
            raise SystemExit(f"{path}: no peaks recorded (a run of an earlier version)")
        d = cfg.grains.diameter
        free_fall = float(
            np.sqrt(2 * cfg.run.gravity * (cfg.domain.height_d - cfg.domain.pack_height_d) * d)
        )
        wall = ds.peak_wall_impact_speed.values
        pair = ds.peak_impact_speed.values
        overlap = ds.peak_overlap.values
        t = ds.time.values
        return {
            "run": (
                f"{run_dir.parent.parent.name}, seed {cfg.run.seed}"
                if run_dir.parent.name == "runs"
                else run_dir.name
            ),
            "width_d": cfg.domain.width_d,
            "diameter_um": round(d * 1e6),
            "fluid": f"{cfg.fluid.name} {cfg.fluid.viscosity * 1e3:g} mPa s",
            "cell": "periodic" if cfg.domain.periodic_x
                    else ("plates" if cfg.plates.friction > 0 else "walled"),
            "t_end": float(t[-1]),
            "normal_stiffness": float(ds.attrs.get("normal_stiffness", _logged_k_n(run_dir))),
            "impact_overlap": cfg.contact.impact_overlap,
            "free_fall": free_fall,
            "wall_impact": float(wall.max()),
            "wall_impact_at": float(t[np.argmax(wall)]),
            "pair_impact": float(pair.max()),
            "pair_impact_at": float(t[np.argmax(pair)]),
            "peak_overlap": float(overlap.max()),
            "peak_overlap_at": float(t[np.argmax(overlap)]),
        }  # fmt: skip


def _logged_k_n(run_dir: Path) -> float:
    """k_n [N/m] from run.log's pack line (files written before it was an attribute)."""
    for line in (run_dir / "run.log").read_text().splitlines():
        if "k_n = " in line:
            return float(line.split("k_n = ", 1)[1].split()[0])
    return float("nan")


def table(rows: list[dict]) -> str:
    head = ("| run | d [um] | fluid | cell, width [d] | to [s] | k_n [N/m] | v_ff [m/s] | "
            "wall impact [m/s] (/ v_ff, at [s]) | pair impact [m/s] (/ v_ff, at [s]) | "
            "largest overlap [d] (/ impact_overlap, at [s]) |")  # fmt: skip
    lines = [head, "|" + " --- |" * 10]
    for r in rows:
        ff = r["free_fall"]
        lines.append(
            f"| {r['run']} | {r['diameter_um']} | {r['fluid']} | {r['cell']}, {r['width_d']:g} | "
            f"{r['t_end']:.3g} | {r['normal_stiffness']:.3g} | {ff:.3f} | "
            f"{r['wall_impact']:.3f} ({r['wall_impact'] / ff:.2f}, {r['wall_impact_at']:.3f}) | "
            f"{r['pair_impact']:.3f} ({r['pair_impact'] / ff:.2f}, {r['pair_impact_at']:.3f}) | "
            f"{r['peak_overlap']:.4f} ({r['peak_overlap'] / r['impact_overlap']:.2f}, "
            f"{r['peak_overlap_at']:.3f}) |"
        )
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="what", required=True)
    r = sub.add_parser("run", help="simulate cases, then tabulate them")
    r.add_argument("cases", nargs="+", choices=sorted(CASES))
    r.add_argument("--out", type=Path, default=ROOT / "results" / "timestep")
    t = sub.add_parser("table", help="tabulate run directories")
    t.add_argument("runs", nargs="+", type=Path)
    args = ap.parse_args()
    if args.what == "run":
        dirs = [run_case(c, args.out).parent for c in args.cases]
    else:
        dirs = [p for p in args.runs if (p / "config.yaml").exists()]
    rows = [peaks(p) for p in dirs]
    print(table(rows))
    sys.stdout.flush()
    print(json.dumps({"benchmark": "contact_peaks", "runs": rows, "machine": machine_info(1)}))


if __name__ == "__main__":
    main()
