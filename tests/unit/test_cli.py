"""The grt command: exit codes and messages."""

import subprocess
import sys

import numpy as np

from granular_rt.cli import main


def test_config_prints_effective_values(capsys, tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("grains:\n  diameter_um: 80\n")
    assert main(["config", str(cfg), "--json"]) == 0
    assert '"diameter_um": 80.0' in capsys.readouterr().out


def test_bad_config_exits_2_with_message_and_no_output(capsys, tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("grains:\n  diameter_um: -1\n")
    out = tmp_path / "pack.npz"
    assert main(["pack", str(cfg), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "grains.diameter_um = -1: must be > 0" in err and "Traceback" not in err
    assert not out.exists()


def test_pack_writes_complete_file(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("domain:\n  width_d: 20\n  height_d: 20\n  pack_height_d: 6\n"
                   "numerics:\n  threads: 1\n")
    out = tmp_path / "sub" / "pack.npz"
    assert main(["pack", str(cfg), "-o", str(out)]) == 0
    data = np.load(out)
    assert data["pos"].shape[0] == data["diameter"].size > 50
    assert sorted(p.name for p in out.parent.iterdir()) == ["pack.npz"]  # no temp left


def test_console_script_runs():
    r = subprocess.run([sys.executable, "-m", "granular_rt.cli", "config", "/nonexistent.yaml"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "cannot read config file" in r.stderr
