"""grt spectra / scaling on synthetic files: outputs and clear errors (exit 2)."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from granular_rt import testing
from granular_rt.analysis.table import read_table
from granular_rt.cli import main
from granular_rt.io import write_atomic

ROOT = Path(__file__).resolve().parents[2]


def grt(*args):
    return subprocess.run([sys.executable, "-m", "granular_rt.cli", *args],
                          capture_output=True, text=True, cwd=ROOT)


@pytest.fixture(scope="module")
def spectra_files(tmp_path_factory):
    """profiles.nc of 3 sizes x 3 replicates (FV surrogate), then grt spectra per size."""
    root = tmp_path_factory.mktemp("fv")
    rng = np.random.default_rng(21)
    out = []
    for d in (80e-6, 210e-6, 570e-6):
        runs = testing.family_vicsek_surrogate(rng, [d], np.geomspace(0.02, 1.0, 10),
                                               n_points=512, n_replicates=3)
        paths = [write_atomic(ds, root / f"p_{int(d * 1e6)}_{i}.nc")
                 for i, ds in enumerate(runs)]
        spec = root / f"s_{int(d * 1e6)}.nc"
        assert main(["spectra", *map(str, paths), "-o", str(spec)]) == 0
        out.append(spec)
    return out


def test_scaling_writes_the_table_and_figure(spectra_files, tmp_path):
    table = tmp_path / "tables" / "exponents.csv"
    fig = tmp_path / "master.png"
    args = ["scaling", *map(str, spectra_files), "--group", "air", "--table", str(table),
            "--figure", str(fig), "--n-boot", "10"]
    assert main(args) == 0
    assert main(["scaling", str(spectra_files[0]), "--group", "one_size", "--table",
                 str(table), "--n-boot", "0"]) == 0
    assert main(args) == 0  # rewriting a group replaces its row
    rows = read_table(table)
    assert [r["group"] for r in rows] == ["air", "one_size"]
    air = rows[0]
    for col in ("zeta", "zeta_err", "z", "z_err", "beta", "beta_err", "tau",
                "collapse_quality", "n_runs", "k_window", "t_window"):
        assert col in air
    assert float(air["zeta"]) == pytest.approx(0.75, abs=0.08)
    assert float(air["z"]) == pytest.approx(1.0, abs=0.15)
    assert air["n_runs"] == "9" and air["k_window"].startswith("dk in [")
    assert "| air |" in table.with_suffix(".md").read_text()
    assert r"\begin{tabular}" in table.with_suffix(".tex").read_text()
    assert fig.stat().st_size > 30_000


def test_scaling_uses_only_the_times_of_its_window(spectra_files, tmp_path):
    table = tmp_path / "exponents.csv"
    assert main(["scaling", *map(str, spectra_files), "--group", "late", "--table",
                 str(table), "--n-boot", "0", "--t-window", "0.03", "0.6"]) == 0
    row = read_table(table)[0]
    lo, hi = (float(v) for v in row["t_window"].split("[")[1].split("]")[0].split(","))
    assert 0.03 <= lo and hi <= 0.6  # the surrogate's times: 0.02 .. 1 s, 10 log-spaced
    # the surrogate scales at all times: its exponents hold in a window that still spans
    # 20x in time (within the tolerances of the full set's test above; over 6x, 0.1-0.6 s,
    # z is poorly constrained: 1.20)
    assert float(row["zeta"]) == pytest.approx(0.75, abs=0.08)
    assert float(row["z"]) == pytest.approx(1.0, abs=0.15)
    r = grt("scaling", str(spectra_files[0]), "--t-window", "2", "3")
    assert r.returncode == 2 and "fewer than 2 times in the window [2, 3] s" in r.stderr
    r = grt("scaling", str(spectra_files[0]), "--t-window", "0.5", "0.1")
    assert r.returncode == 2 and "the start must be below the end" in r.stderr


def test_scaling_and_spectra_refuse_bad_input(spectra_files, tmp_path):
    r = grt("scaling", str(tmp_path / "missing.nc"), "--table", str(tmp_path / "t.csv"))
    assert r.returncode == 2 and "no such file" in r.stderr
    one = tmp_path / "one_time.nc"
    with xr.open_dataset(spectra_files[0]) as ds:
        write_atomic(ds.isel(time=[0]).load(), one)
    r = grt("scaling", str(one), "--n-boot", "0")
    assert r.returncode == 2 and "a collapse needs >= 2" in r.stderr
    assert "Traceback" not in r.stderr
    # replicates of different sizes are not replicates
    p80 = sorted(spectra_files[0].parent.glob("p_80_*.nc"))[0]
    p570 = sorted(spectra_files[0].parent.glob("p_570_*.nc"))[0]
    r = grt("spectra", str(p80), str(p570), "-o", str(tmp_path / "s.nc"))
    assert r.returncode == 2 and "replicates must share d" in r.stderr


def test_table_with_a_baseline_writes_the_shifts(tmp_path, capsys):
    from granular_rt.analysis.table import write_rows

    rows = [{"group": g, "zeta": zeta, "zeta_err": 0.03, "z": 1.0, "z_err": 0.04, "beta": 0.7,
             "beta_err": 0.05, "tau": 0.01, "collapse_quality": 1.0, "n_runs": 3,
             "k_window": "", "t_window": "", "zeta_hdc": 0.7, "zeta_hdc_err": 0.1,
             "tau_err": 0.001, "zeta_over_z": zeta, "n_boot": 10}
            for g, zeta in (("study_base", 0.75), ("study_hs", 0.70))]
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    write_rows(a, rows[:1])
    write_rows(b, rows[1:])
    out = tmp_path / "sensitivity.csv"
    assert main(["table", str(b), str(a), "-o", str(out), "--baseline", "study_base",
                 "--change", "study_hs=fluid.porosity_mapping = hele_shaw"]) == 0
    got = read_table(out)
    assert [r["group"] for r in got] == ["study_base", "study_hs"]  # the baseline first
    assert float(got[1]["d_zeta"]) == pytest.approx(-0.05)
    assert float(got[1]["d_zeta_err"]) == pytest.approx(np.hypot(0.03, 0.03))
    assert float(got[0]["d_z"]) == 0.0
    assert "| study_hs | fluid.porosity_mapping = hele_shaw | 0.700 +- 0.030 | -0.050 +- " \
           "0.042 |" in out.with_suffix(".md").read_text()
    assert main(["table", str(a), "-o", str(out), "--baseline", "nope"]) == 2
    assert "--baseline nope: no such group among ['study_base']" in capsys.readouterr().err
    assert main(["table", str(a), "-o", str(out), "--baseline", "study_base", "--change",
                 "oops"]) == 2
    assert "expected GROUP=TEXT" in capsys.readouterr().err


def test_table_with_a_reference_sets_the_published_values_beside_ours(tmp_path, capsys):
    from granular_rt.analysis.table import write_rows

    row = {"group": "air", "zeta": 0.85, "zeta_err": 0.05, "z": 0.8, "z_err": 0.04,
           "beta": 0.7, "beta_err": float("nan"), "tau": 0.01, "collapse_quality": 1.0,
           "n_runs": 3, "k_window": "", "t_window": "", "zeta_hdc": 0.7, "zeta_hdc_err": 0.1,
           "tau_err": 0.001, "zeta_over_z": 0.85 / 0.8, "n_boot": 10}
    a = tmp_path / "a.csv"
    write_rows(a, [row])
    out = tmp_path / "exponents.csv"
    assert main(["table", str(a), "-o", str(out),
                 "--reference", "paper:zeta=0.75,z=1,beta=0.75"]) == 0
    md = out.with_suffix(".md").read_text()
    assert "| from paper |" in md.splitlines()[0]
    # (0.85 - 0.75) / 0.05 = +2.0, (0.8 - 1) / 0.04 = -5.0; beta has no error
    assert "| zeta +2.0 sigma, z -5.0 sigma, beta n/a |" in md
    assert "| paper | 0.75 | 1 | 0.75 |" in md
    assert "from paper" in out.with_suffix(".tex").read_text()
    assert [r["group"] for r in read_table(out)] == ["air"]  # the csv keeps its rows
    for bad, msg in (("paper", "expected NAME:zeta=V"), ("paper:q=1", "'q=1' is not one of"),
                     ("paper:zeta=x", "'x' is not a number")):
        assert main(["table", str(a), "-o", str(out), "--reference", bad]) == 2
        assert msg in capsys.readouterr().err


def test_windows_gives_a_row_per_fit_window_and_says_which_have_no_fit(spectra_files,
                                                                       tmp_path):
    table = tmp_path / "windows.csv"
    assert main(["windows", *map(str, spectra_files), "--group", "fv", "--table", str(table),
                 "--k-window", "0.3", "3.0", "--k-window", "0.5", "1.0",
                 "--t-window", "0.02", "1.0", "--t-window", "0.03", "0.6",
                 "--n-boot", "0"]) == 0
    rows = {r["group"]: r for r in read_table(table)}
    assert sorted(rows) == ["fv dk 0.3-3 t 0.02-1 s", "fv dk 0.3-3 t 0.03-0.6 s",
                            "fv dk 0.5-1 t 0.02-1 s", "fv dk 0.5-1 t 0.03-0.6 s"]
    # the same exponents as grt scaling with that window (the surrogate: 0.75 and 1)
    one = tmp_path / "one.csv"
    assert main(["scaling", *map(str, spectra_files), "--group", "x", "--table", str(one),
                 "--k-window", "0.3", "3.0", "--t-window", "0.03", "0.6",
                 "--n-boot", "0"]) == 0
    ref = read_table(one)[0]
    for key in ("zeta", "z", "beta"):
        assert float(rows["fv dk 0.3-3 t 0.03-0.6 s"][key]) == pytest.approx(float(ref[key]),
                                                                             rel=1e-9)
    assert float(ref["zeta"]) == pytest.approx(0.75, abs=0.08)
    # a window of less than half a decade has no fit, and the row says why
    bad = rows["fv dk 0.5-1 t 0.02-1 s"]
    assert bad["zeta"] == "nan"
    assert "no fit: the zeta window d k in [0.5, 1] spans 0.30 decades" in bad["t_window"]
