"""The examples are documentation: run each one (shrunk where its header says how)."""

import runpy
import sys
from pathlib import Path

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
