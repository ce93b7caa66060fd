"""What a benchmark ran on, for the JSON line it prints last: the CPU model, its caches, the
threads available and used, the Python and numba versions. Speeds differ between CPUs (the
same DEM benchmark has read 2.30x and 1.64x LAMMPS on two machines), so every number is
reported with the machine that gave it."""

from __future__ import annotations

import os
import platform
import subprocess


def _lscpu() -> dict:
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return {}
    info = {}
    for line in out.splitlines():
        key, sep, value = line.partition(":")
        if sep:
            info[key.strip()] = value.strip()
    return info


def machine_info(threads: int | None = None) -> dict:
    """The machine's description (``threads``: the threads the benchmark used)."""
    cpu = _lscpu()
    model = cpu.get("Model name") or platform.processor() or platform.machine()
    caches = {k.split()[0]: cpu[k] for k in ("L1d cache", "L2 cache", "L3 cache") if k in cpu}
    try:
        import numba

        numba_version = numba.__version__
    except ImportError:
        numba_version = None
    return {
        "cpu": model,
        "caches": caches,
        "cpus": os.cpu_count(),
        "threads_used": threads,
        "machine": platform.machine(),
        "python": platform.python_version(),
        "numba": numba_version,
    }
