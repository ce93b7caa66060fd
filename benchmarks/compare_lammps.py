"""granular-rt's DEM and LAMMPS side by side on the same 2D problem.

Both start from the same settled pack (positions and diameters, grains at rest, no contact
history), with the same stiffnesses, damping, friction, walls, gravity, time step and
neighbour skin; LAMMPS runs pair gran/hooke/history + fix wall/gran + fix enforce2d
(`benchmarks/lammps_dem.in`, Debian package `lammps`). Throughput is particle-steps per
second of the stepping loop alone (LAMMPS's "Loop time"; our loop, JIT excluded).

    python benchmarks/compare_lammps.py --grains 40000 --steps 2000 [--threads 1] [--pairs 5]
        [--case resting]

``--case`` picks the standard case's variant (``dem_throughput.py``): the pack falling
(default) or resting on the lid with its contacts, as an experiment-sized run's pack is.

With ``--pairs P`` the two codes run P times in turn (ours, LAMMPS, ours, ...), and the
medians and ranges are reported: the machine's speed drifts by ~10 % from run to run, for
both codes alike, so a single pair can mislead.

Cost: a few minutes at 40,000 grains (pack building is cached in benchmarks/out/), ~15 s
per pair after that. Prints a JSON line last.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import dem_throughput as ours  # noqa: E402
from machine import machine_info  # noqa: E402 (benchmarks/machine.py)


def write_lammps_data(path: Path, pos, diam, density, width, height):
    """LAMMPS data file (atom_style sphere: id type diameter density x y z).

    LAMMPS computes the mass of a sphere as density * 4/3 pi r^3 whatever the dimension,
    so the grain density gives the same masses as ours (checked in the log: total mass).
    """
    d = float(np.mean(diam))
    lines = [
        "granular-rt pack",
        "",
        f"{len(pos)} atoms",
        "1 atom types",
        f"0 {width:.17g} xlo xhi",
        f"0 {height:.17g} ylo yhi",
        f"{-d:.17g} {d:.17g} zlo zhi",
        "",
        "Atoms # sphere",
        "",
    ]
    lines += [
        f"{i + 1} 1 {diam[i]:.17g} {density:.17g} {pos[i, 0]:.17g} {pos[i, 1]:.17g} 0.0"
        for i in range(len(pos))
    ]
    path.write_text("\n".join(lines) + "\n")


def run_lammps(
    n_grains: int,
    steps: int,
    threads: int,
    cache: Path,
    skin: float | None = None,
    case: str = "falling",
) -> dict:
    """Run the LAMMPS twin; returns its throughput and total mass."""
    from granular_rt.dem import sphere_mass
    from granular_rt.model import derive

    lmp = shutil.which("lmp") or shutil.which("lmp_serial")
    if lmp is None:
        raise SystemExit("LAMMPS not found: apt-get install lammps")
    pos, diam, _ = ours.build_pack(n_grains, cache)
    cfg = ours.standard_config(n_grains, threads, skin)
    derived = derive(cfg)
    law, dt = derived.law, derived.time_step
    d = cfg.grains.diameter
    m = float(sphere_mass(np.array(d), cfg.grains.density))
    # gran/hooke/history damps with m_eff * gamma: our gamma_n = damp sqrt(m_eff), so
    # gamma_lammps = damp / sqrt(m_eff), exact for nominal pairs (m_eff = m/2) and walls (m)
    gn = law.damp / math.sqrt(0.5 * m)
    gnw = law.wall_damp / math.sqrt(m)
    width, height = cfg.domain.width_d * d, cfg.domain.height_d * d
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "pack.data"
        write_lammps_data(data, pos, diam, cfg.grains.density, width, height)
        variables = dict(
            data=data,
            kn=law.k_n,
            kt=law.k_t,
            gn=gn,
            gt=gn * law.tangential_damping_ratio,
            gnw=gnw,
            gtw=gnw * law.tangential_damping_ratio,
            mu=law.friction,
            dt=dt,
            steps=steps,
            W=width,
            H=height,
            skin=cfg.numerics.skin * d,
            gy=ours.GRAVITY_SIGN[case],
        )
        cmd = [lmp, "-in", str(HERE / "lammps_dem.in"), "-log", str(Path(tmp) / "log"), "-nocite"]
        for k, v in variables.items():
            cmd += ["-var", k, str(v)]
        env = {"OMP_NUM_THREADS": str(threads), "PATH": "/usr/bin:/bin"}
        if threads > 1:
            cmd = ["mpirun", "--allow-run-as-root", "-np", str(threads), *cmd]
        out = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True).stdout
    loop = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+)", out)
    if loop is None:
        raise RuntimeError(f"no 'Loop time' in LAMMPS output:\n{out[-2000:]}")
    seconds = float(loop.group(1))
    mass_rows = re.findall(
        r"^\s+\d+\s+(\d+)\s+([0-9.eE+-]+)\s+([0-9.eE+-]+)\s*$", out, re.MULTILINE
    )
    total_mass = float(mass_rows[0][1]) if mass_rows else float("nan")
    return {
        "seconds": seconds,
        "particle_steps_per_second": round(len(pos) * steps / seconds),
        "total_mass": total_mass,
        "our_total_mass": float(np.sum(sphere_mass(diam, cfg.grains.density))),
    }


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--grains", type=int, default=40000)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--pairs", type=int, default=1, help="side-by-side runs, interleaved")
    ap.add_argument("--cache", type=Path, default=HERE / "out")
    ap.add_argument("--skin", type=float, default=None, help="Verlet skin [d], both codes")
    ap.add_argument("--case", choices=ours.CASES, default="falling")
    args = ap.parse_args(argv)
    if args.pairs < 1:
        ap.error(f"--pairs {args.pairs}: at least 1")
    skin = ["--skin", str(args.skin)] if args.skin else []
    ours_ps, theirs_ps, ratios = [], [], []
    for _ in range(args.pairs):
        mine = ours.main(
            [
                "--grains",
                str(args.grains),
                "--steps",
                str(args.steps),
                "--threads",
                str(args.threads),
                "--cache",
                str(args.cache),
                "--case",
                args.case,
                *skin,
            ]
        )
        theirs = run_lammps(args.grains, args.steps, args.threads, args.cache, args.skin, args.case)
        ours_ps.append(mine["particle_steps_per_second"])
        theirs_ps.append(theirs["particle_steps_per_second"])
        ratios.append(ours_ps[-1] / theirs_ps[-1])
    result = {
        "case": args.case,
        "grains": mine["grains"],
        "steps": args.steps,
        "threads": args.threads,
        "pairs": args.pairs,
        "granular_rt_particle_steps_per_second": round(float(np.median(ours_ps))),
        "lammps_particle_steps_per_second": round(float(np.median(theirs_ps))),
        "speedup": round(float(np.median(ratios)), 2),
        "speedup_range": [round(min(ratios), 2), round(max(ratios), 2)],
        "granular_rt_all": ours_ps,
        "lammps_all": theirs_ps,
        "mass_check": round(theirs["total_mass"] / theirs["our_total_mass"], 6),
        "skin_d": mine["skin_d"],
        "contacts_per_grain": mine["contacts_per_grain"],
    }
    print(json.dumps({**result, **machine_info(threads=args.threads)}))
    return result


if __name__ == "__main__":
    main()
