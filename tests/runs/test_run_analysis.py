"""A run's figures and analysis: snapshots, runs side by side, profiles and spectra, and
profiles from images of the run rendered as disks."""

import numpy as np
import pytest
import xarray as xr

from granular_rt.cli import main

from .helpers import grt, render_disks


def test_plot_snapshots(reference, tmp_path):
    fig = tmp_path / "snap.png"
    assert (
        main(
            [
                "plot",
                "snapshots",
                str(reference / "fields.nc"),
                "-o",
                str(fig),
                "--times",
                "0",
                "0.03",
                "0.06",
            ]
        )
        == 0
    )
    assert fig.stat().st_size > 20_000
    r = grt("plot", "snapshots", str(reference / "fields.nc"), "-o", str(fig), "--times", "1")
    assert r.returncode == 2 and "outside the file's" in r.stderr


def test_plot_sizes_puts_runs_side_by_side(reference, tmp_path):
    from PIL import Image

    fig = tmp_path / "sizes.png"
    f = str(reference / "fields.nc")
    one = tmp_path / "one.png"
    assert main(["plot", "sizes", f, f, f, "-o", str(fig), "--times", "0", "0.03"]) == 0
    assert main(["plot", "sizes", f, "-o", str(one), "--times", "0", "0.03"]) == 0
    (w3, h3), (w1, h1) = Image.open(fig).size, Image.open(one).size
    assert fig.stat().st_size > 20_000 and h3 == h1 and w3 > 2.5 * w1  # 3 columns, 2 rows
    assert main(["plot", "sizes", f, f, "-o", str(one)]) == 0  # half and all of the run
    r = grt("plot", "sizes", f, "-o", str(fig), "--times", "1")
    assert r.returncode == 2 and "outside the file's" in r.stderr
    r = grt("plot", "snapshots", f, f, "-o", str(fig))
    assert r.returncode == 2 and "one fields.nc" in r.stderr


def test_profiles_and_spectra_of_a_run(reference, tmp_path):
    prof = tmp_path / "profiles.nc"
    assert main(["profiles", str(reference / "fields.nc"), "-o", str(prof)]) == 0
    with xr.open_dataset(prof) as p:
        assert p.sizes["time"] >= 5 and p.sizes["x"] == 30
        assert p.attrs["grain_diameter"] == pytest.approx(140e-6)
        assert 0.7 < p.attrs["pack_solid_fraction"] < 0.9
        front = p.front_height.values / p.attrs["grain_diameter"]
        assert np.all((front > 5) & (front < 30))
    spec = tmp_path / "spectra.nc"
    assert main(["spectra", str(prof), "-o", str(spec)]) == 0
    with xr.open_dataset(spec) as s:
        assert s.attrs["n_replicates"] == 1 and s.power.dims == ("time", "k")
        assert s.k.attrs["units"] == "rad/m"
    r = grt("spectra", str(prof), str(prof), "-o", str(tmp_path / "twice.nc"))
    assert r.returncode == 2 and "one run given twice" in r.stderr
    r = grt("spectra", str(prof), str(reference / "fields.nc"), "-o", str(spec))
    assert r.returncode == 2 and "no variable density_profile" in r.stderr


def test_profiles_from_images_match_the_fields(reference, tmp_path):
    """The run's solid fraction as a 16-bit TIFF stack and as 8-bit PNGs: the image chain
    gives the field-based profiles (to the grey-value quantisation); rendered grains (white
    disks, 4 pixels per d) give the same front within two grain diameters."""
    import imageio.v3 as iio
    import tifffile

    from granular_rt.analysis.profiles import profiles_from_fields

    with xr.open_dataset(reference / "fields.nc") as ds:
        ds = ds.load()
    d = ds.attrs["grain_diameter"]
    sf = np.clip(ds.solid_fraction.values, 0, 1)[:, ::-1, :]  # image row 0 at the top
    (tmp_path / "tif").mkdir()
    tifffile.imwrite(tmp_path / "tif" / "stack.tif", (sf * 65535).round().astype(np.uint16))
    (tmp_path / "png").mkdir()
    for i, frame in enumerate(sf):
        iio.imwrite(tmp_path / "png" / f"frame_{i:04d}.png", (frame * 255).round().astype(np.uint8))
    rate = 1.0 / float(ds.time[1] - ds.time[0])
    want = profiles_from_fields(ds.assign(solid_fraction=ds.solid_fraction.clip(0, 1)))
    for kind, tol in (("tif", 1e-4), ("png", 3e-3)):
        out = tmp_path / f"{kind}.nc"
        assert (
            main(
                [
                    "profiles-from-images",
                    str(tmp_path / kind),
                    "--grain-diameter",
                    str(d),
                    "--pixel-size",
                    str(d),
                    "--frame-rate",
                    str(rate),
                    "-o",
                    str(out),
                ]
            )
            == 0
        )
        with xr.open_dataset(out) as got:
            assert got.sizes["time"] == want.sizes["time"]
            np.testing.assert_allclose(got.density_profile, want.density_profile, atol=tol)
            np.testing.assert_allclose(got.front_height, want.front_height, atol=0.05 * d)
            assert got.attrs["grain_diameter"] == d
    # rendered grains
    with xr.open_dataset(reference / "grains.nc") as g:
        g = g.load()
    (tmp_path / "cam").mkdir()
    w = float(ds.x[-1] + ds.x[0])
    h = float(ds.y[-1] + ds.y[0])
    for i in range(g.sizes["time"]):
        img = render_disks(g.x.values[i], g.y.values[i], g.diameter.values, w, h, d / 4)
        iio.imwrite(tmp_path / "cam" / f"f{i}.png", img)
    out = tmp_path / "cam.nc"
    assert (
        main(
            [
                "profiles-from-images",
                str(tmp_path / "cam"),
                "--grain-diameter",
                str(d),
                "--pixel-size",
                str(d / 4),
                "--frame-rate",
                str(1.0 / 0.02),
                "-o",
                str(out),
            ]
        )
        == 0
    )
    with xr.open_dataset(out) as cam:
        fronts = want.front_height.sel(time=cam.time.values, method="nearest").values
        # point-sampled disks against cloud-in-cell cells of 1 d: measured <= 1.3 d apart
        np.testing.assert_allclose(cam.front_height.values, fronts, atol=2.0 * d)


def test_profiles_from_images_refuses_bad_input(tmp_path):
    def images():
        return grt("profiles-from-images", str(tmp_path), "--grain-diameter", "1e-4",
                   "--pixel-size", "1e-5", "--frame-rate", "100", "-o",
                   str(tmp_path / "p.nc"))  # fmt: skip

    r = images()
    assert r.returncode == 2 and "no PNG or TIFF images" in r.stderr
    (tmp_path / "a.png").write_bytes(b"not a png")
    r = images()
    assert r.returncode == 2 and "cannot read the image" in r.stderr
    # frames whose grey values mean different things: 8 and 16 bits, grey and RGBA
    import imageio.v3 as iio

    for mixed in (np.full((20, 20), 60000, np.uint16), np.full((20, 20, 4), 200, np.uint8)):
        iio.imwrite(tmp_path / "a.png", np.full((20, 20), 100, np.uint8))
        iio.imwrite(tmp_path / "b.png", mixed)
        r = images()
        assert r.returncode == 2 and "the first is 8-bit grey" in r.stderr, r.stderr
