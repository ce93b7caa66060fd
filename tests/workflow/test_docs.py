"""docs/reproduction.md shows only workflow outputs of config/paper.yaml and its companion,
and of config/hele_shaw.yaml (the Hele-Shaw cell)."""

import re
import subprocess

import pytest
import yaml

from .conftest import ROOT, SNAKEMAKE

DOC = ROOT / "docs" / "reproduction.md"
IMG = ROOT / "docs" / "img" / "reproduction"


def dry_run_outputs(config: str, out) -> set:
    """Every output file of a config's jobs (a dry run into an empty folder)."""
    r = subprocess.run(
        [*SNAKEMAKE, "-n", "--configfile", config, "--config", f"output={out}"],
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
    return out, outputs


_PARTS = ("", "_periodic", "_hele_shaw")


def test_every_figure_of_the_reproduction_is_a_workflow_output(paper_outputs):
    shown = set(re.findall(r"img/reproduction/([A-Za-z0-9_.~-]+\.png)", DOC.read_text()))
    sources = yaml.safe_load((IMG / "sources.yaml").read_text())
    kept = {p.name for p in IMG.glob("*.png")}
    assert shown == set(sources) == kept
    out, outputs = paper_outputs
    for name, source in sources.items():
        path = (
            source.replace("results/paper_periodic/", f"{out}_periodic/")
            .replace("results/hele_shaw/", f"{out}_hele_shaw/")
            .replace("results/paper/", f"{out}/")
        )
        assert path in outputs, f"{name}: {source} is made by neither config"


def test_every_table_the_reproduction_cites_is_a_workflow_output(paper_outputs):
    cited = set(re.findall(r"tables/([A-Za-z0-9_]+\.md)", DOC.read_text()))
    assert {"exponents.md", "seeds_air.md", "windows_air.md"} <= cited
    out, outputs = paper_outputs
    for table in cited:
        assert any(f"{out}{part}/tables/{table}" in outputs for part in _PARTS), table


def test_the_refresh_copies_what_it_finds_and_reports_the_rest(tmp_path):
    import importlib.util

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
