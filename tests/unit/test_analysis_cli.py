"""grt spectra / scaling on synthetic files: outputs and clear errors (exit 2)."""

import csv
import math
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
    return subprocess.run(
        [sys.executable, "-m", "granular_rt.cli", *args], capture_output=True, text=True, cwd=ROOT
    )


@pytest.fixture(scope="module")
def spectra_files(tmp_path_factory):
    """profiles.nc of 3 sizes x 3 replicates (FV surrogate), then grt spectra per size."""
    root = tmp_path_factory.mktemp("fv")
    rng = np.random.default_rng(21)
    out = []
    for d in (80e-6, 210e-6, 570e-6):
        runs = testing.family_vicsek_surrogate(
            rng, [d], np.geomspace(0.02, 1.0, 20), n_points=512, n_replicates=3
        )
        paths = [write_atomic(ds, root / f"p_{int(d * 1e6)}_{i}.nc") for i, ds in enumerate(runs)]
        spec = root / f"s_{int(d * 1e6)}.nc"
        assert main(["spectra", *map(str, paths), "-o", str(spec)]) == 0
        out.append(spec)
    return out


def test_scaling_writes_the_table_and_figure(spectra_files, tmp_path):
    table = tmp_path / "tables" / "exponents.csv"
    fig = tmp_path / "master.png"
    args = [
        "scaling",
        *map(str, spectra_files),
        "--group",
        "air",
        "--table",
        str(table),
        "--figure",
        str(fig),
        "--n-boot",
        "10",
        "--test-exponents",
        "0.75",
        "1",
        "--test-name",
        "paper",
    ]
    assert main(args) == 0
    assert (
        main(
            [
                "scaling",
                str(spectra_files[0]),
                "--group",
                "one_size",
                "--table",
                str(table),
                "--n-boot",
                "0",
                "--test-exponents",
                "0.75",
                "1",
            ]
        )
        == 0
    )
    assert main(args) == 0  # rewriting a group replaces its row
    rows = read_table(table)
    assert [r["group"] for r in rows] == ["air", "one_size"]
    air = rows[0]
    for col in (
        "zeta",
        "zeta_stat",
        "zeta_sys",
        "z",
        "z_stat",
        "z_sys",
        "beta",
        "tau",
        "collapse_quality",
        "n_runs",
        "k_range_lo",
        "t_window_lo",
        "status",
        "reasons",
        "verdict",
        "test_p_collapse",
    ):
        assert col in air
    assert float(air["zeta"]) == pytest.approx(0.75, abs=0.08)
    assert float(air["z"]) == pytest.approx(1.0, abs=0.15)
    assert float(air["zeta_stat"]) > 0 and float(air["zeta_sys"]) > 0
    assert air["n_runs"] == "9" and float(air["t_window_lo"]) == pytest.approx(0.02)
    assert air["test_name"] == "paper" and air["verdict"].startswith("consistent")
    # without resamples: no statistical errors, and the table says so and what it leaves
    assert rows[1]["zeta_stat"] == "nan" and "no resamples (n_boot 0)" in rows[1]["reasons"]
    assert rows[1]["test_p_collapse"] == "nan"
    assert rows[1]["verdict"].endswith("systematic errors only)"), rows[1]["verdict"]
    md = table.with_suffix(".md").read_text()
    assert "| air |" in md and "| test of paper |" in md and "+- 0.000" not in md
    assert r"\begin{tabular}" in table.with_suffix(".tex").read_text()
    assert fig.stat().st_size > 30_000


def test_scaling_uses_only_the_times_of_its_window(spectra_files, tmp_path):
    table = tmp_path / "exponents.csv"
    assert (
        main(
            [
                "scaling",
                *map(str, spectra_files),
                "--group",
                "late",
                "--table",
                str(table),
                "--n-boot",
                "0",
                "--t-window",
                "0.03",
                "0.6",
            ]
        )
        == 0
    )
    row = read_table(table)[0]
    lo, hi = float(row["t_window_lo"]), float(row["t_window_hi"])
    assert 0.03 <= lo and hi <= 0.6  # the surrogate's times: 0.02 .. 1 s, 20 log-spaced
    assert float(row["zeta"]) == pytest.approx(0.75, abs=0.08)
    assert float(row["z"]) == pytest.approx(1.0, abs=0.15)
    r = grt("scaling", str(spectra_files[0]), "--t-window", "2", "3")
    assert r.returncode == 2 and "fewer than 2 times in the window [2, 3] s" in r.stderr
    r = grt("scaling", str(spectra_files[0]), "--t-window", "0.5", "0.1")
    assert r.returncode == 2 and "the start must be below the end" in r.stderr


def test_scaling_takes_alternative_analyses_for_the_systematic_error(
    spectra_files, tmp_path, capsys
):
    table = tmp_path / "exponents.csv"
    files = list(map(str, spectra_files))
    assert (
        main(
            [
                "scaling",
                *files,
                "--table",
                str(table),
                "--n-boot",
                "0",
                "--systematic",
                "band",
                *files,
            ]
        )
        == 0
    )
    assert "zeta systematic parts: k range" in capsys.readouterr().err
    # the budget in the table: per exponent, each choice's largest shift; the same files as
    # the alternative band shift nothing, and the parts add in quadrature to the total
    row = next(csv.DictReader(table.open()))
    zeta = dict(p.rsplit(" ", 1) for p in row["systematics"].split("; ")[0][6:].split(", "))
    assert set(zeta) == {"k range", "t window", "band"} and float(zeta["band"]) == 0.0
    assert math.hypot(*map(float, zeta.values())) == pytest.approx(float(row["zeta_sys"]), rel=0.05)
    assert main(["scaling", *files, "--systematic", "band", files[0]]) == 2
    assert "--systematic band: 1 files for a group of 3" in capsys.readouterr().err
    assert main(["scaling", *files, "--n-boot", "-5"]) == 2
    assert "--n-boot: -5 resamples: must be 0 to 10,000" in capsys.readouterr().err
    assert main(["scaling", *files, "--test-exponents", "0.75"]) == 2
    assert "ZETA Z [BETA], got 1 numbers" in capsys.readouterr().err


def test_seeds_fits_each_replicate_alone_and_gives_the_scatter(spectra_files, tmp_path):
    table = tmp_path / "seeds.csv"
    assert (
        main(
            [
                "seeds",
                *map(str, spectra_files),
                "--group",
                "fv",
                "--table",
                str(table),
                "--t-window",
                "0.02",
                "1.0",
            ]
        )
        == 0
    )
    rows = {r["group"]: r for r in read_table(table)}
    assert sorted(rows) == ["fv seed 0", "fv seed 1", "fv seed 2", "fv seed to seed"]
    zetas = [float(rows[f"fv seed {i}"]["zeta"]) for i in range(3)]
    scatter = rows["fv seed to seed"]
    assert float(scatter["zeta"]) == pytest.approx(np.mean(zetas), rel=1e-5)  # (6 digits)
    assert float(scatter["zeta_stat"]) == pytest.approx(np.std(zetas, ddof=1), rel=1e-4)
    assert scatter["zeta_sys"] == "nan" and rows["fv seed 0"]["n_runs"] == "3"
    assert "resamples" not in rows["fv seed 0"]["reasons"]  # (one seed: nothing to resample)
    assert float(scatter["zeta"]) == pytest.approx(0.75, abs=0.1)


def test_spectra_periodic_overrides_the_attribute(spectra_files, tmp_path):
    p = sorted(spectra_files[0].parent.glob("p_80_*.nc"))
    for flag, want in (("--periodic", 1), ("--no-periodic", 0)):
        out = tmp_path / f"s{want}.nc"
        assert main(["spectra", *map(str, p), "-o", str(out), flag]) == 0
        with xr.open_dataset(out) as ds:
            assert ds.attrs["periodic"] == want
            assert ds.attrs["periodic_from"].startswith("given")
    with xr.open_dataset(tmp_path / "s1.nc") as a, xr.open_dataset(tmp_path / "s0.nc") as b:
        assert not np.allclose(a.power.values, b.power.values)  # one windowed, one not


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


def _row(group, zeta, **extra):
    return {
        "group": group,
        "status": "ok",
        "zeta": zeta,
        "zeta_stat": 0.03,
        "zeta_sys": 0.04,
        "z": 1.0,
        "z_stat": 0.04,
        "z_sys": 0.03,
        "beta": 0.7,
        "beta_stat": 0.05,
        "beta_sys": float("nan"),
        "tau": 0.01,
        "collapse_quality": 1.0,
        "n_runs": 3,
        "n_boot": 10,
        **extra,
    }


def test_table_with_a_baseline_writes_the_shifts(tmp_path, capsys):
    from granular_rt.analysis.table import write_rows

    rows = [_row("study_base", 0.75), _row("study_hs", 0.70)]
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    write_rows(a, rows[:1])
    write_rows(b, rows[1:])
    out = tmp_path / "sensitivity.csv"
    assert (
        main(
            [
                "table",
                str(b),
                str(a),
                "-o",
                str(out),
                "--baseline",
                "study_base",
                "--change",
                "study_hs=fluid.porosity_mapping = hele_shaw",
            ]
        )
        == 0
    )
    got = read_table(out)
    assert [r["group"] for r in got] == ["study_base", "study_hs"]  # the baseline first
    assert float(got[1]["d_zeta"]) == pytest.approx(-0.05)
    # other runs, analysed alike: the shift's error is statistical (0.03 each) ...
    assert float(got[1]["d_zeta_err"]) == pytest.approx(np.hypot(0.03, 0.03))
    # ... the row's own error total (0.03 and 0.04)
    assert float(got[1]["zeta_err"]) == pytest.approx(0.05)
    assert float(got[0]["d_z"]) == 0.0
    assert (
        "| study_hs | fluid.porosity_mapping = hele_shaw | 0.700 +- 0.05 | -0.050 +- "
        "0.042 |" in out.with_suffix(".md").read_text()
    )
    assert main(["table", str(a), "-o", str(out), "--baseline", "nope"]) == 2
    assert "baseline nope: no such group among ['study_base']" in capsys.readouterr().err
    assert (
        main(["table", str(a), "-o", str(out), "--baseline", "study_base", "--change", "oops"]) == 2
    )
    assert "expected GROUP=TEXT" in capsys.readouterr().err


def test_table_with_a_reference_sets_the_published_values_beside_ours(tmp_path, capsys):
    from granular_rt.analysis.table import write_rows

    row = _row("air", 0.85, z=0.8, beta_stat=float("nan"))
    row["zeta_stat"], row["zeta_sys"] = 0.03, 0.04  # total 0.05
    row["z_stat"], row["z_sys"] = 0.04, float("nan")
    undetermined = _row(
        "slab", float("nan"), reasons="zeta: the best collapse lies on the search bound zeta = 0"
    )
    a = tmp_path / "a.csv"
    write_rows(a, [row, undetermined])
    out = tmp_path / "exponents.csv"
    assert (
        main(["table", str(a), "-o", str(out), "--reference", "paper:zeta=0.75,z=1,beta=0.75"]) == 0
    )
    md = out.with_suffix(".md").read_text()
    assert "| from paper |" in md
    # (0.85 - 0.75) / 0.05 = +2.0, (0.8 - 1) / 0.04 = -5.0; beta has no error
    assert "| zeta +2.0 sigma, z -5.0 sigma, beta n/a |" in md
    assert "| 0.850 +- 0.03 +- 0.04 | 0.800 +- 0.04 +- n/a |" in md
    assert "| slab | undetermined |" in md and "search bound zeta = 0 |" in md
    assert "| paper | 0.75 | 1 | 2.5 | 0.75 |" in md  # gamma = (1 + 2 zeta) / z
    assert "from paper" in out.with_suffix(".tex").read_text()
    assert [r["group"] for r in read_table(out)] == ["air", "slab"]  # the csv keeps its rows
    for bad, msg in (
        ("paper", "expected NAME:zeta=V"),
        ("paper:q=1", "'q=1' is not one of"),
        ("paper:zeta=x", "'x' is not a number"),
    ):
        assert main(["table", str(a), "-o", str(out), "--reference", bad]) == 2
        assert msg in capsys.readouterr().err


def test_windows_gives_a_row_per_fit_window_and_says_which_have_no_fit(spectra_files, tmp_path):
    table = tmp_path / "windows.csv"
    assert (
        main(
            [
                "windows",
                *map(str, spectra_files),
                "--group",
                "fv",
                "--table",
                str(table),
                "--k-window",
                "0.3",
                "3.0",
                "--k-window",
                "0.5",
                "1.0",
                "--t-window",
                "0.02",
                "1.0",
                "--t-window",
                "0.03",
                "0.6",
                "--n-boot",
                "0",
            ]
        )
        == 0
    )
    rows = {r["group"]: r for r in read_table(table)}
    assert sorted(rows) == [
        "fv dk 0.3-3 t 0.02-1 s",
        "fv dk 0.3-3 t 0.03-0.6 s",
        "fv dk 0.5-1 t 0.02-1 s",
        "fv dk 0.5-1 t 0.03-0.6 s",
    ]
    # the same exponents as grt scaling with that window (the surrogate: 0.75 and 1)
    one = tmp_path / "one.csv"
    assert (
        main(
            [
                "scaling",
                *map(str, spectra_files),
                "--group",
                "x",
                "--table",
                str(one),
                "--k-window",
                "0.3",
                "3.0",
                "--t-window",
                "0.03",
                "0.6",
                "--n-boot",
                "0",
            ]
        )
        == 0
    )
    ref = read_table(one)[0]
    for key in ("zeta", "z", "beta", "zeta_s"):
        assert float(rows["fv dk 0.3-3 t 0.03-0.6 s"][key]) == pytest.approx(
            float(ref[key]), rel=1e-9
        )
    assert float(ref["zeta_s"]) == pytest.approx(0.75, abs=0.08)
    # a slope window of less than half a decade below the cut: no slope, and the row says
    # why; the collapse does not use the window
    bad = rows["fv dk 0.5-1 t 0.02-1 s"]
    assert bad["zeta_s"] == "nan" and float(bad["zeta"]) == pytest.approx(0.75, abs=0.08)
    assert "zeta_s: no curve has half a decade of the k window below the cut" in bad["reasons"]


def test_the_band_is_a_dependence_not_an_error(tmp_path, capsys):
    """--dependence band: the same runs with another band are fitted in full and reported
    beside the nominal (the dependence table, the figure), and the nominal's errors hold
    only the k and t windows: a band whose profiles are the nominal's doubled in amplitude
    moves nothing but what the fit should not see anyway."""
    rng = np.random.default_rng(31)
    nominal, other = [], []
    for d in (80e-6, 210e-6, 570e-6):
        runs = testing.family_vicsek_surrogate(
            rng, [d], np.geomspace(0.02, 1.0, 16), n_points=512, n_replicates=3
        )
        for band, bucket in ((10, nominal), (5, other)):
            reps = [ds.assign_attrs(band_height_d=float(band), cell_d=1.0) for ds in runs]
            if band == 5:  # another observable: rougher by a factor 2 at every k
                reps = [ds.assign(density_profile=2 * ds.density_profile) for ds in reps]
            paths = [
                write_atomic(ds, tmp_path / f"b{band}_{int(d * 1e6)}_{i}.nc")
                for i, ds in enumerate(reps)
            ]
            spec = tmp_path / f"s{band}_{int(d * 1e6)}.nc"
            assert main(["spectra", *map(str, paths), "-o", str(spec)]) == 0
            bucket.append(str(spec))
    table, dep = tmp_path / "exponents.csv", tmp_path / "dep" / "air.csv"
    args = ["scaling", *nominal, "--group", "air", "--table", str(table), "--n-boot", "4"]
    args += ["--dependence", "band", *other, "--dependence-table", str(dep)]
    args += ["--figure", str(tmp_path / "master.png")]
    assert main(args) == 0
    assert "with band 5 d, cell 1 d (band)" in capsys.readouterr().err
    row = next(csv.DictReader(table.open()))
    assert "band" not in row["systematics"] and "k range" in row["systematics"]
    rows = list(csv.DictReader(dep.open()))
    assert [(r["choice"], r["setting"]) for r in rows] == [
        ("nominal", "band 10 d, cell 1 d"),
        ("band", "band 5 d, cell 1 d"),
    ]
    # a factor 2 in amplitude leaves the exponents (measured: the same to 1e-3)
    assert float(rows[1]["zeta"]) == pytest.approx(float(rows[0]["zeta"]), abs=0.02)
    assert (tmp_path / "master.png").stat().st_size > 0
    merged = tmp_path / "dependence.csv"
    assert main(["table", str(dep), "-o", str(merged), "--dependence"]) == 0
    assert "band 5 d, cell 1 d" in merged.with_suffix(".md").read_text()
    assert main(["table", str(dep), str(dep), "-o", str(merged), "--dependence"]) == 2
    assert "repeat a group's setting" in capsys.readouterr().err
    assert main(["table", str(table), "-o", str(merged), "--dependence"]) == 2
    assert "not dependence tables" in capsys.readouterr().err
