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


def test_config_prints_what_it_derives(capsys, tmp_path):
    """grt config's derived block: k_n as given, the lightest pair's contact time (half the
    mass of the smallest grain, 0.9 d, at e = 0.5: pi / sqrt((k/m)(1 - zeta^2)) with
    zeta = -ln e / sqrt(pi^2 + ln^2 e)), dt = t_c / steps_per_contact, the steps to t_end."""
    from granular_rt.config import Numerics

    cfg = tmp_path / "c.yaml"
    cfg.write_text("contact:\n  normal_stiffness: 50\nrun:\n  t_end: 0.01\n")
    assert main(["config", str(cfg)]) == 0
    out = capsys.readouterr().out
    m = 0.5 * 1050 * np.pi / 6 * (0.9 * 140e-6) ** 3
    ln_e = np.log(0.5)
    t_c = np.sqrt(m / 50 * (np.pi**2 + ln_e**2))
    assert "normal stiffness k_n: 50 N/m (contact.normal_stiffness)" in out
    assert f"contact time t_c: {t_c:.4g} s" in out
    dt = t_c / Numerics().steps_per_contact
    assert f"DEM time step dt: {dt:.4g} s" in out
    assert f"DEM steps to run.t_end: {round(0.01 / dt)}" in out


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
    cfg.write_text(
        "domain:\n  width_d: 20\n  height_d: 20\n  pack_height_d: 6\nnumerics:\n  threads: 1\n"
    )
    out = tmp_path / "sub" / "pack.npz"
    assert main(["pack", str(cfg), "-o", str(out)]) == 0
    data = np.load(out)
    assert data["pos"].shape[0] == data["diameter"].size > 50
    assert sorted(p.name for p in out.parent.iterdir()) == ["pack.npz"]  # no temp left


def test_pack_shows_the_settling_on_a_terminal(tmp_path):
    """On a terminal (a pty of 40 x 100), `grt pack` shows a bar that ends at 1000 per mille
    (settled); off one (-q, or a pipe) it shows none."""
    import fcntl
    import os
    import pty
    import struct
    import termios

    cfg = tmp_path / "c.yaml"
    cfg.write_text(
        "domain:\n  width_d: 40\n  height_d: 40\n  pack_height_d: 20\nnumerics:\n  threads: 1\n"
    )
    outputs = []
    for quiet in ([], ["-q"]):
        parent, child = pty.openpty()
        fcntl.ioctl(child, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 100, 0, 0))
        r = subprocess.run(
            [
                sys.executable,
                "-m",
                "granular_rt.cli",
                "pack",
                str(cfg),
                "-o",
                str(tmp_path / "p.npz"),
                *quiet,
            ],
            stderr=child,
            stdout=subprocess.PIPE,
            timeout=300,
        )
        os.close(child)
        seen = b""
        while True:
            try:
                chunk = os.read(parent, 65536)
            except OSError:
                break
            if not chunk:
                break
            seen += chunk
        os.close(parent)
        assert r.returncode == 0
        outputs.append(seen.decode())
    assert "packing and settling" in outputs[0] and "1000/1000" in outputs[0]
    assert "packing" not in outputs[1]


def test_version_names_the_package_version_and_commit():
    import re

    from granular_rt import __version__

    r = subprocess.run(
        [sys.executable, "-m", "granular_rt.cli", "--version"], capture_output=True, text=True
    )
    assert r.returncode == 0
    commit = r"([0-9a-f]{40}(\+dirty)?|unknown)"
    assert re.fullmatch(rf"grt {re.escape(__version__)} \(commit {commit}\)\n", r.stdout), r.stdout


def test_console_script_runs():
    r = subprocess.run(
        [sys.executable, "-m", "granular_rt.cli", "config", "/nonexistent.yaml"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "/nonexistent.yaml: no such file" in r.stderr


def test_a_config_that_cannot_run_at_t0_is_a_config_error_and_leaves_nothing(tmp_path):
    """Grains of 1 nm in air: the fluid drag's relaxation time is below the time step at
    t = 0. That is the config's fault: exit 2 with the key to change, no run directory."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    run = tmp_path / "run"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "granular_rt.cli",
            "simulate",
            str(root / "config" / "example.yaml"),
            "--set",
            "grains.diameter_um=0.001",
            "-o",
            str(run),
            "-q",
        ],
        capture_output=True,
        text=True,
        cwd=root,
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "the configuration cannot run: at t = 0" in r.stderr and "numerics.dt" in r.stderr
    assert not run.exists()


def test_faults_of_the_machine_and_bad_outputs_are_one_line(tmp_path):
    """-o under a file or where nothing can be written: exit 1, one line naming the place;
    a figure in an unknown format, a junk table: exit 2, one line; --debug shows the
    traceback."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    example = str(root / "config" / "example.yaml")
    blocker = tmp_path / "file"
    blocker.write_text("x")

    def grt(*args):
        return subprocess.run(
            [sys.executable, "-m", "granular_rt.cli", *args],
            capture_output=True,
            text=True,
            cwd=root,
        )

    r = grt("simulate", example, "-o", str(blocker / "run"), "-q")
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert r.stderr.count("\n") == 1 and str(blocker) in r.stderr
    junk = tmp_path / "junk.csv"
    junk.write_text("a,b\n1,2\n")
    r = grt("table", str(junk), "-o", str(tmp_path / "t.csv"))
    assert r.returncode == 2 and "not an exponent table" in r.stderr
    assert not (tmp_path / "t.csv").exists()
    r = grt("--debug", "table", str(junk), "-o", str(tmp_path / "t.csv"))
    assert "Traceback" in r.stderr


def test_runs_out_of_reach_are_refused_before_any_work(tmp_path):
    """A time step that implies 6e13 steps, a cell whose grains cannot fit in memory: exit 2,
    one line, nothing written."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    example = str(root / "config" / "example.yaml")
    for sets, message in (
        (["numerics.dt=1e-15"], "above numerics.max_steps"),
        (
            ["domain.width_d=100000", "domain.height_d=10000", "domain.pack_height_d=5000"],
            "GiB are free here",
        ),
    ):
        run = tmp_path / "run"
        r = subprocess.run(
            [
                sys.executable,
                "-m",
                "granular_rt.cli",
                "simulate",
                example,
                *[a for s in sets for a in ("--set", s)],
                "-o",
                str(run),
                "-q",
            ],
            capture_output=True,
            text=True,
            cwd=root,
        )
        assert r.returncode == 2 and message in r.stderr, r.stderr
        assert not run.exists()


def test_importing_the_library_leaves_hdf5_locking_alone():
    """Only grt and a Simulation switch HDF5's file locks off (they read and append run files
    side by side); a program that imports the analysis keeps its environment."""
    code = (
        "import os, granular_rt.io, granular_rt.analysis.scaling; "
        "print(os.environ.get('HDF5_USE_FILE_LOCKING'))"
    )
    env = {k: v for k, v in __import__("os").environ.items() if k != "HDF5_USE_FILE_LOCKING"}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert r.stdout.strip() == "None", r.stderr


def test_the_command_line_reference_is_current(monkeypatch):
    """docs/cli.md is what `python -m granular_rt.cli.reference` makes from the parser, at
    any terminal width (regenerate it when a command or its help changes)."""
    from pathlib import Path

    from granular_rt.cli.parser import reference_markdown

    monkeypatch.setenv("COLUMNS", "60")
    doc = Path(__file__).resolve().parents[2] / "docs" / "cli.md"
    assert doc.read_text() == reference_markdown(), (
        "python -m granular_rt.cli.reference > docs/cli.md"
    )
    assert __import__("os").environ["COLUMNS"] == "60"
