"""A battery of bad inputs, tried as a new user would: every one ends in exit 2 (bad input) or 1
(a fault of the machine) with one line on stderr that names the file, the key or the value,
never a traceback, and leaves no output behind."""

import os
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from granular_rt.cli import main
from granular_rt.io import write_atomic
from granular_rt.testing import banded_fields as _fields

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = str(ROOT / "config" / "example.yaml")


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """Files to feed the commands: configs that are not configs, fields that are not fields."""
    d = tmp_path_factory.mktemp("inputs")
    files = {
        "random.yaml": os.urandom(256),
        "utf16.yaml": "grains:\n  diameter_um: 80\n".encode("utf-16"),
        "empty.yaml": b"",
        "nul.yaml": b"grains:\n  diameter_um: 80\x00\n",
        "duplicate.yaml": b"grains:\n  diameter_um: 80\n  diameter_um: 140\n",
        "bomb.yaml": b"a: &a [x, x, x, x, x, x, x, x, x]\nb: &b [*a, *a, *a, *a, *a, *a, *a]\n"
        b"grains:\n  diameter_um: [*b, *b, *b, *b, *b, *b, *b, *b]\n",
        "list.yaml": b"- grains\n- domain\n",
        "unknown.yaml": b"grains:\n  diameter: 80\n",
        "typed.yaml": b"domain:\n  width_d: wide\n",
        "junk.nc": b"CDF\x01" + os.urandom(300),
        "junk.csv": b"a,b\n1,2\n",
        "text.png": b"not an image",
    }
    for name, content in files.items():
        (d / name).write_bytes(content)
    fields = _fields([40, 38, 35, 33], nx=32, ny=60, seed=1)
    write_atomic(fields, d / "fields.nc")
    unfinished = fields.copy()
    unfinished.attrs["complete"] = 0
    write_atomic(unfinished, d / "unfinished.nc")
    flat = xr.Dataset({"solid_fraction": (("t", "x"), np.zeros((3, 4)))})
    write_atomic(flat, d / "wrong_dims.nc")
    (d / "junk_run").mkdir()
    (d / "junk_run" / "fields.nc").write_text("x")
    (d / "junk_resume").mkdir()
    (d / "junk_resume" / "config.yaml").write_text("grains: [")
    (d / "empty_dir").mkdir()
    (d / "blocker").write_text("a file, not a directory")
    return d


def _cases():
    """(id, argv with {d} for the inputs folder and {o} for a fresh output, exit code, words
    the line must hold)."""
    sim = ["simulate", EXAMPLE, "-q", "-o", "{o}/run"]
    return [
        # configurations
        ("random-bytes", ["simulate", "{d}/random.yaml", "-q", "-o", "{o}/run"], 2, "random.yaml"),
        ("utf16", ["simulate", "{d}/utf16.yaml", "-q", "-o", "{o}/run"], 2, "utf16.yaml"),
        ("empty", ["simulate", "{d}/empty.yaml", "-q", "-o", "{o}/run"], 2, "empty"),
        ("nul", ["config", "{d}/nul.yaml"], 2, "nul.yaml"),
        ("duplicate-key", ["config", "{d}/duplicate.yaml"], 2, "diameter_um"),
        ("alias-bomb", ["config", "{d}/bomb.yaml"], 2, "bomb.yaml"),
        ("not-a-mapping", ["config", "{d}/list.yaml"], 2, "list.yaml"),
        ("unknown-key", ["config", "{d}/unknown.yaml"], 2, "diameter"),
        ("mistyped", ["config", "{d}/typed.yaml"], 2, "width_d"),
        ("missing-config", ["config", "{d}/nothing.yaml"], 2, "nothing.yaml"),
        ("directory-config", ["config", "{d}/empty_dir"], 2, "empty_dir"),
        ("set-syntax", ["config", EXAMPLE, "--set", "grains.diameter_um"], 2, "diameter_um"),
        ("set-unknown", ["config", EXAMPLE, "--set", "grains.size=3"], 2, "grains.size"),
        ("set-section", ["config", EXAMPLE, "--set", "nosuch.key=3"], 2, "nosuch"),
        ("negative-diameter", [*sim, "--set", "grains.diameter_um=-1"], 2, "diameter_um"),
        ("tiny-grains", [*sim, "--set", "grains.diameter_um=0.001"], 2, "t = 0"),
        ("absurd-dt", [*sim, "--set", "numerics.dt=1e-15"], 2, "max_steps"),
        (
            "no-memory",
            [
                *sim,
                "--set",
                "domain.width_d=100000",
                "--set",
                "domain.height_d=10000",
                "--set",
                "domain.pack_height_d=5000",
            ],
            2,
            "GiB",
        ),
        ("pack-too-tall", [*sim, "--set", "domain.pack_height_d=90"], 2, "pack_height_d"),
        ("nan-value", [*sim, "--set", "run.t_end=nan"], 2, "t_end"),
        ("inf-value", [*sim, "--set", "run.t_end=inf"], 2, "t_end"),
        ("pack-suffix", ["pack", EXAMPLE, "-o", "{o}/pack.txt"], 2, ".npz"),
        # run directories
        ("empty-output", ["simulate", EXAMPLE, "-q", "-o", ""], 2, "-o ''"),
        ("junk-run-dir", ["simulate", EXAMPLE, "-q", "-o", "{d}/junk_run"], 2, "junk_run"),
        ("output-under-file", ["simulate", EXAMPLE, "-q", "-o", "{d}/blocker/run"], 1, "blocker"),
        ("output-in-proc", ["simulate", EXAMPLE, "-q", "-o", "/proc/grt-run"], 1, "/proc"),
        ("resume-nothing", ["resume", "{d}/nothing", "-q"], 2, "nothing"),
        ("resume-empty", ["resume", "{d}/empty_dir", "-q"], 2, "empty_dir"),
        ("resume-junk", ["resume", "{d}/junk_resume", "-q"], 2, "junk_resume"),
        # analysis inputs
        ("profiles-missing", ["profiles", "{d}/nothing.nc", "-o", "{o}/p.nc"], 2, "nothing.nc"),
        ("profiles-junk", ["profiles", "{d}/junk.nc", "-o", "{o}/p.nc"], 2, "junk.nc"),
        (
            "profiles-wrong-dims",
            ["profiles", "{d}/wrong_dims.nc", "-o", "{o}/p.nc"],
            2,
            "wrong_dims.nc",
        ),
        (
            "profiles-unfinished",
            ["profiles", "{d}/unfinished.nc", "-o", "{o}/p.nc"],
            2,
            "--allow-incomplete",
        ),
        (
            "profiles-band",
            ["profiles", "{d}/fields.nc", "--band", "-1", "-o", "{o}/p.nc"],
            2,
            "band",
        ),
        (
            "profiles-threshold",
            ["profiles", "{d}/fields.nc", "--threshold", "2", "-o", "{o}/p.nc"],
            2,
            "threshold",
        ),
        (
            "profiles-cell",
            ["profiles", "{d}/fields.nc", "--cell", "0.3", "-o", "{o}/p.nc"],
            2,
            "cell",
        ),
        ("reduce-junk", ["reduce", "{d}/junk.nc", "-o", "{o}/r.nc"], 2, "junk.nc"),
        ("spectra-of-fields", ["spectra", "{d}/fields.nc", "-o", "{o}/s.nc"], 2, "fields.nc"),
        ("spectra-junk", ["spectra", "{d}/junk.nc", "-o", "{o}/s.nc"], 2, "junk.nc"),
        ("scaling-junk", ["scaling", "{d}/junk.nc", "--table", "{o}/t.csv"], 2, "junk.nc"),
        ("scaling-of-fields", ["scaling", "{d}/fields.nc", "--table", "{o}/t.csv"], 2, "fields.nc"),
        ("scaling-n-boot", ["scaling", "{d}/fields.nc", "--n-boot", "-5"], 2, "n-boot"),
        ("table-junk", ["table", "{d}/junk.csv", "-o", "{o}/t.csv"], 2, "junk.csv"),
        ("table-missing", ["table", "{d}/nothing.csv", "-o", "{o}/t.csv"], 2, "nothing.csv"),
        ("info-junk", ["info", "{d}/junk.nc"], 2, "junk.nc"),
        ("plot-format", ["plot", "snapshots", "{d}/fields.nc", "-o", "{o}/x.xyz"], 2, "xyz"),
        (
            "images-empty",
            [
                "profiles-from-images",
                "{d}/empty_dir",
                "--grain-diameter",
                "1e-4",
                "--pixel-size",
                "1e-5",
                "--frame-rate",
                "100",
                "-o",
                "{o}/p.nc",
            ],
            2,
            "empty_dir",
        ),
    ]


CASES = _cases()


@pytest.mark.parametrize("argv, code, words", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_a_bad_input_is_one_line_and_leaves_nothing(inputs, tmp_path, capsys, argv, code, words):
    out = tmp_path / "out"
    out.mkdir()
    args = [a.replace("{d}", str(inputs)).replace("{o}", str(out)) for a in argv]
    before = sorted(p.name for p in inputs.rglob("*"))
    assert main(args) == code
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.count("\n") == 1 and err.startswith("grt ") and words in err, err
    assert len(err) < 400, err  # a value in the message is shortened
    assert list(out.iterdir()) == []  # no output, not even a temporary
    assert sorted(p.name for p in inputs.rglob("*")) == before  # the inputs are untouched
