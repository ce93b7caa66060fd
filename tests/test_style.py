"""The code is checked and formatted as CI and pre-commit expect: ruff check, ruff format and
snakefmt (their versions are pinned in pyproject.toml's test extra)."""

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PYTHON = ["src", "tests", "benchmarks", "examples", "docs"]
SNAKE = ["Snakefile", *sorted(str(p.relative_to(ROOT)) for p in ROOT.glob("workflow/rules/*.smk"))]


@pytest.mark.parametrize(
    "command",
    [
        ["ruff", "check", *PYTHON],
        ["ruff", "format", "--check", *PYTHON],
        ["snakefmt", "--check", *SNAKE],
    ],
    ids=["ruff-check", "ruff-format", "snakefmt"],
)
def test_the_code_is_clean(command):
    if shutil.which(command[0]) is None:
        pytest.fail(f"{command[0]} is not installed (pip install -e '.[test]')")
    r = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, (r.stdout + r.stderr)[-3000:]


#: the most lines a source module holds (docs/developing.md, "Layout": one concern a module)
MAX_MODULE_LINES = 400


def test_no_source_module_is_longer_than_its_limit():
    sizes = {
        str(p.relative_to(ROOT)): len(p.read_text().splitlines())
        for p in (ROOT / "src" / "granular_rt").rglob("*.py")
    }
    assert len(sizes) > 60
    long = {path: n for path, n in sizes.items() if n > MAX_MODULE_LINES}
    assert not long, f"modules over {MAX_MODULE_LINES} lines: {long}"
