"""The smoke sweep, run once per session and shared by the workflow tests."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def smk(*args, out, extra=()):
    """snakemake on the smoke config with --cores 2, writing under `out`."""
    return subprocess.run(
        [
            *SNAKEMAKE,
            "--cores",
            "2",
            "--configfile",
            "config/smoke.yaml",
            *map(str, extra),
            "--config",
            f"output={out}",
            *args,
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )


@pytest.fixture(scope="session")
def smoke(tmp_path_factory):
    """The smoke sweep run locally: its results directory (a path with a space: every rule
    quotes what it passes to the shell)."""
    out = tmp_path_factory.mktemp("smoke") / "with space" / "results"
    r = smk(out=out)
    assert r.returncode == 0, r.stderr[-3000:]
    return out
