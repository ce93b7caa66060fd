"""docs/reproduction.md shows only workflow outputs of config/paper.yaml and its companion,
of config/hele_shaw.yaml (the Hele-Shaw cell) and of config/experiment.yaml (the
experiment's cell), the README's default figure's tables are the default sweep's, and every
number it and the README quote as value +- stat +- sys is a
kept table's (docs/tables/)."""

import csv
import importlib.util
import math
import re
import subprocess

import pytest
import yaml

from .conftest import ROOT, SNAKEMAKE

DOC = ROOT / "docs" / "reproduction.md"
IMG = ROOT / "docs" / "img" / "reproduction"
TABLES = ROOT / "docs" / "tables"


def dry_run_outputs(config, out) -> set:
    """Every output file of a config's jobs (a dry run into an empty folder); ``config``:
    a config file, or a list of them (merged in order)."""
    configs = [config] if isinstance(config, str) else list(config)
    r = subprocess.run(
        [*SNAKEMAKE, "-n", "--configfile", *configs, "--config", f"output={out}"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    outputs = set()
    for line in (r.stdout + r.stderr).splitlines():
        if line.strip().startswith("output:"):
            outputs.update(p.strip() for p in line.split("output:", 1)[1].split(","))
    return outputs


@pytest.fixture(scope="module")
def paper_outputs(tmp_path_factory):
    """The outputs of config/paper.yaml (and its companion, in OUT_periodic) and of
    config/hele_shaw.yaml (in OUT_hele_shaw)."""
    out = tmp_path_factory.mktemp("docs") / "paper"
    outputs = dry_run_outputs("config/paper.yaml", out)
    outputs |= dry_run_outputs("config/hele_shaw.yaml", f"{out}_hele_shaw")
    outputs |= dry_run_outputs("config/experiment.yaml", f"{out}_experiment")
    outputs |= dry_run_outputs("config/experiment_sizes.yaml", f"{out}_experiment_sizes")
    outputs |= dry_run_outputs(
        ["config/paper.yaml", "config/reanalysis/paper.yaml"], f"{out}_reanalysis"
    )
    # the default sweep, and the same with two threads a run (its own output folder)
    outputs |= dry_run_outputs("config/config.yaml", f"{out}_default")
    outputs |= dry_run_outputs("config/config.yaml", f"{out}_default/two_threads")
    return out, outputs


_PARTS = (
    "",
    "_periodic",
    "_hele_shaw",
    "_experiment",
    "_experiment_sizes",
    "_reanalysis",
    "_default",
)


def _local(source: str, out) -> str:
    """A results/ path of sources.yaml as the dry runs' outputs name it."""
    for sweep, part in (
        ("reanalysis/paper", "_reanalysis"),
        ("paper_periodic", "_periodic"),
        ("hele_shaw", "_hele_shaw"),
        ("experiment_sizes", "_experiment_sizes"),
        ("experiment", "_experiment"),
        ("paper", ""),
    ):
        if source.startswith(f"results/{sweep}/"):
            return source.replace(f"results/{sweep}/", f"{out}{part}/")
    if source.startswith("results/"):  # the default sweep's (output: results)
        return source.replace("results/", f"{out}_default/", 1)
    return source


def test_every_figure_of_the_reproduction_is_a_workflow_output(paper_outputs):
    shown = set(re.findall(r"img/reproduction/([A-Za-z0-9_.~-]+\.png)", DOC.read_text()))
    sources = yaml.safe_load((IMG / "sources.yaml").read_text())
    kept = {p.name for p in IMG.glob("*.png")}
    assert shown == set(sources) == kept
    out, outputs = paper_outputs
    for name, source in sources.items():
        assert _local(source, out) in outputs, f"{name}: {source} is made by no config"


def test_every_table_the_reproduction_cites_is_a_workflow_output(paper_outputs):
    cited = set(re.findall(r"tables/([A-Za-z0-9_]+\.md)", DOC.read_text()))
    assert {"exponents.md", "fronts.md", "dependence.md", "windows_air.md"} <= cited
    out, outputs = paper_outputs
    for table in cited:
        assert any(f"{out}{part}/tables/{table}" in outputs for part in _PARTS), table


def test_the_refresh_copies_what_it_finds_and_reports_the_rest(tmp_path):
    import numpy as np
    from PIL import Image

    spec = importlib.util.spec_from_file_location("refresh", IMG / "refresh.py")
    refresh = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(refresh)
    src = tmp_path / "results" / "paper" / "figures" / "stages" / "periodic.png"
    src.parent.mkdir(parents=True)
    grey = np.tile(np.linspace(0, 255, 300, dtype=np.uint8), (40, 1))
    Image.fromarray(grey).convert("RGB").save(src)
    dest = tmp_path / "docs"
    dest.mkdir()
    code = refresh.refresh(
        tmp_path, only=["stages_periodic.png", "periodic_master_air.png"], dest=dest
    )
    assert code == 1  # periodic_master_air.png's source is missing
    assert sorted(p.name for p in dest.iterdir()) == ["stages_periodic.png"]
    copy = Image.open(dest / "stages_periodic.png")
    assert copy.mode == "P" and copy.size == (300, 40)
    back = np.asarray(copy.convert("L"), dtype=float)
    assert np.abs(back - grey).max() <= 255 / 64  # 64 levels of grey


def _refresh():
    spec = importlib.util.spec_from_file_location("tables_refresh", TABLES / "refresh.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_kept_table_is_a_workflow_output(paper_outputs):
    sources = yaml.safe_load((TABLES / "sources.yaml").read_text())
    kept = {str(p.relative_to(TABLES)) for p in TABLES.rglob("*") if p.suffix in (".md", ".csv")}
    assert set(sources) == kept
    out, outputs = paper_outputs
    for name, source in sources.items():
        assert _local(source, out) in outputs, f"{name}: {source} is made by no config"


def test_the_pages_table_blocks_hold_the_kept_tables():
    refresh = _refresh()
    for page in refresh.PAGES:
        text = page.read_text()
        assert refresh.filled(text) == text, f"{page}: python docs/tables/refresh.py"


def _cells() -> set:
    """Every exponent of every kept table as its .md shows it: value +- stat +- sys."""
    from granular_rt.analysis.results import error_text

    cells = set()
    for path in TABLES.rglob("*.csv"):
        with path.open() as f:
            for row in csv.DictReader(f):
                for key in row:
                    if f"{key}_stat" not in row or f"{key}_sys" not in row:
                        continue
                    try:
                        v, st, sy = (
                            float(row[k] or "nan") for k in (key, f"{key}_stat", f"{key}_sys")
                        )
                    except ValueError:
                        continue
                    if math.isfinite(v):
                        cells.add(f"{v:.3f} +- {error_text(st)} +- {error_text(sy)}")
    return cells


def test_every_number_the_pages_quote_is_a_kept_tables():
    """A "value +- stat +- sys" in the README, docs/reproduction.md or docs/workflow.md is,
    character for character, a cell of one of the tables docs/tables/ keeps (the
    workflow's)."""
    cells = _cells()
    # (an error ends with a digit: a sentence's full stop is not part of it)
    pattern = re.compile(r"-?\d+\.\d{3} \+- (?:[0-9.e-]*\d|n/a) \+- (?:[0-9.e-]*\d|n/a)")
    for page in (*_refresh().PAGES, ROOT / "docs" / "workflow.md"):
        quoted = pattern.findall(" ".join(page.read_text().split()))  # (across line ends)
        assert quoted, page
        missing = sorted(set(quoted) - cells)
        assert not missing, f"{page.name} quotes what no kept table holds: {missing[:8]}"


EXPERIMENT = {
    "defaults": ROOT / "data" / "paper" / "experiment",
    "stiffer contacts": ROOT / "data" / "timestep" / "experiment",
}
SIZES = ROOT / "data" / "paper" / "experiment_sizes"
RISE_TIMES = (0.1, 0.15, 0.2, 0.23)  # [s], the pages' "front's rise at" columns


def _profiles(path, out):
    """grt profiles of one kept run in the workflow's cells of 1 d, loaded."""
    import xarray as xr

    from granular_rt.cli import main

    assert main(["profiles", str(path), "--cell", "1", "-o", str(out)]) == 0
    with xr.open_dataset(out) as p:
        return p.load()


def _lifetime(path, tmp_path) -> tuple[dict, list[str]]:
    """grt profiles and grt fronts of one kept run (the workflow's defaults: band 10 d,
    threshold 0.5, cells of 1 d): its lifetime row, and the front's rise above its first
    height [d] at RISE_TIMES, "(ended)" after its front ended."""
    from granular_rt.analysis.lifetime import lifetime_row

    p = _profiles(path, tmp_path / "profiles.nc")
    row = lifetime_row(p, path.stem)
    h = p["front_height"]
    d = float(p.attrs["grain_diameter"])
    at = [h.sel(time=t, method="nearest") for t in RISE_TIMES]
    rises = [
        "(ended)" if float(a["time"]) > row["front_ends_s"] + 1e-6 else f"{float(a - h[0]) / d:.0f}"
        for a in at
    ]
    return row, rises


def _front_cells(row: dict, rises: list[str]) -> str:
    end = row["run_end_s"] if row["reason"] == "the run's end" else row["front_ends_s"]
    return (
        f"{row['band_filled_s']:.3g} s | {end:.3g} s | {row['reason']} | "
        f"{row['highest_rise_d']:.0f} d | {', '.join(rises)} d |"
    )


@pytest.mark.parametrize(
    "contacts, path",
    [(c, p) for c, folder in EXPERIMENT.items() for p in sorted(folder.glob("*.nc"))],
    ids=lambda v: v.stem if hasattr(v, "stem") else v.replace(" ", "-"),
)
def test_the_experiment_s_fronts_are_its_kept_runs(contacts, path, tmp_path):
    """Each kept run of the experiment's cell (at the defaults, and seed 0 with stiffer
    contacts) has its row in the page's table as grt profiles and grt fronts read it."""
    row, rises = _lifetime(path, tmp_path)
    variant = "periodic" if path.stem.startswith("study~periodic_") else "plates"
    seed = path.stem.rsplit("~", 1)[1]
    text = f"| {variant}, {contacts} | {seed} | {_front_cells(row, rises)}"
    assert text in DOC.read_text(), text


@pytest.mark.parametrize("path", sorted(SIZES.glob("*.nc")), ids=lambda p: p.stem)
def test_the_sizes_fronts_are_their_kept_runs(path, tmp_path):
    """Each kept run of config/experiment_sizes.yaml has its row in the page's table of the
    grain sizes in the experiment's cell, as grt profiles and grt fronts read it."""
    row, rises = _lifetime(path, tmp_path)
    text = f"| {row['diameter_um']:g} um | {_front_cells(row, rises)}"
    assert text in DOC.read_text(), text


def test_the_sizes_fingers_are_their_kept_runs(tmp_path):
    """The page's front rises and finger wavelengths of the three sizes in the experiment's
    cell are grt fingers' of the kept runs (profiles in cells of 1 d, the workflow's)."""
    from granular_rt.analysis.fingers import size_invariance
    from granular_rt.analysis.spectra import spectra_dataset

    paths = sorted(SIZES.glob("*.nc"), key=lambda p: int(re.search(r"diameter~(\d+)", p.name)[1]))
    spectra = [
        spectra_dataset([_profiles(path, tmp_path / f"profiles{i}.nc")])
        for i, path in enumerate(paths)
    ]
    inv = size_invariance(spectra)
    assert [round(d * 1e6) for d in inv["grain_diameter"].values] == [80, 140, 210]

    def at(name, t):
        return ", ".join(f"{v:.1f}" for v in inv[name].sel(time=t, method="nearest").values)

    def three(text):
        a, b, c = text.split(", ")
        return f"{a}, {b} and {c}"

    text = (
        f"by 0.1 s they have risen {three(at('front_rise_d', 0.1))} d (80, 140 and 210 um), "
        f"by 0.17 s {three(at('front_rise_d', 0.17))} d, and the fingers widen alike, "
        f"2 pi / <k> = {three(at('wavelength_d', 0.1))} d at 0.1 s, then "
        f"{three(at('wavelength_d', 0.15))} d at 0.15 s"
    )
    assert text in " ".join(DOC.read_text().split()), text
