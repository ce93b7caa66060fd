"""The examples are documentation: run each one (shrunk where its header says how)."""

import runpy
import sys
from pathlib import Path

import numpy as np

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_falling_pack_example(tmp_path, monkeypatch):
    argv = [
        "falling_pack.py",
        "-o",
        str(tmp_path),
        "--set",
        "domain.width_d=30",
        "--set",
        "domain.height_d=30",
        "--set",
        "domain.pack_height_d=10",
        "--set",
        "run.t_end=0.003",
    ]
    monkeypatch.setattr(sys, "argv", argv)
    runpy.run_path(str(EXAMPLES / "falling_pack.py"), run_name="__main__")
    png = tmp_path / "falling_pack.png"
    assert png.exists() and png.stat().st_size > 10_000


SMALL = ["domain.width_d=30", "domain.height_d=30", "domain.pack_height_d=10"]


def _run(name, argv, monkeypatch):
    monkeypatch.setattr(sys, "argv", [name, *argv])
    return runpy.run_path(str(EXAMPLES / name), run_name="not_main")["main"](argv)


def test_synthetic_exponents_example(monkeypatch, capsys):
    result = _run("synthetic_exponents.py", ["--points", "256", "--boot", "4"], monkeypatch)
    out = capsys.readouterr().out
    assert "test of the truth:" in out
    # (a shrunk group: the collapse still finds zeta and z of the surrogate)
    assert abs(result.exponent("zeta").value - 0.75) < 0.1
    assert abs(result.exponent("z").value - 1.0) < 0.2


def test_liquid_run_example(tmp_path, monkeypatch):
    sets = [a for s in SMALL for a in ("--set", s)]
    fields = _run("liquid_run.py", ["-o", str(tmp_path), "--t-end", "0.005", *sets],
                  monkeypatch)  # fmt: skip
    assert fields == tmp_path / "fields.nc"
    assert (tmp_path / "snapshots.png").stat().st_size > 10_000


def test_images_to_profiles_example(tmp_path, monkeypatch):
    sets = [a for s in [*SMALL, "run.t_end=0.01"] for a in ("--set", s)]
    from_images, from_fields = _run("images_to_profiles.py", ["-o", str(tmp_path), *sets],
                                    monkeypatch)  # fmt: skip
    assert len(list((tmp_path / "frames").glob("*.png"))) == from_fields.sizes["time"]
    # sensor noise of 0.02 on 1-cell blocks: the profiles agree to a few times that
    a, b = from_images.density_profile.values, from_fields.density_profile.values
    both = np.isfinite(a) & np.isfinite(b)
    assert both.any() and np.max(np.abs(a - b)[both]) < 0.1
