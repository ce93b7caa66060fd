"""numba's cache of a package's kernels follows edits of any of its files
(granular_rt.kernel_cache): numba itself checks only a cached function's own file."""

import subprocess
import sys
import textwrap

from granular_rt import kernel_cache

CALLER = """
from numba import njit
from .leaf import value

@njit(cache=True)
def twice():
    return 2 * value()
"""
LEAF = "from numba import njit\n\n@njit(cache=True)\ndef value():\n    return {}\n"
RUN = textwrap.dedent(
    """
    import sys
    sys.path.insert(0, {root!r})
    from granular_rt import kernel_cache
    from pathlib import Path
    if {guard}:
        kernel_cache.refresh(Path({root!r}) / "pkg")
    from pkg.caller import twice
    print(twice())
    """
)


def _package(tmp_path, leaf_value):
    pkg = tmp_path / "pkg"
    pkg.mkdir(exist_ok=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "caller.py").write_text(CALLER)
    (pkg / "leaf.py").write_text(LEAF.format(leaf_value))
    return pkg


def _twice(tmp_path, guard=True):
    code = RUN.format(root=str(tmp_path), guard=guard)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return int(out.stdout.split()[-1])


def test_an_edited_callee_reaches_its_cached_caller(tmp_path):
    """A cached kernel calling a cached kernel of another file: after the callee's file is
    edited (its caller's file unchanged), a new process runs the new callee."""
    _package(tmp_path, 1)
    assert _twice(tmp_path) == 2
    assert list((tmp_path / "pkg" / "__pycache__").glob("*.nbc"))  # it was cached
    assert _twice(tmp_path) == 2
    (tmp_path / "pkg" / "leaf.py").write_text(LEAF.format(5))
    assert _twice(tmp_path) == 10


def test_refresh_purges_only_when_the_source_changed(tmp_path):
    """The first call and a call after an edit delete the cached kernels and nothing
    else; an unchanged source deletes nothing; a package whose __pycache__ cannot be
    made is left alone."""
    pkg = _package(tmp_path, 1)
    cache = pkg / "__pycache__"
    cache.mkdir()
    kept = cache / "caller.cpython-311.pyc"

    def fill():
        for name in ("caller.twice-5.py311.nbi", "caller.twice-5.py311.nbc"):
            (cache / name).write_text("x")
        kept.write_text("x")

    fill()
    assert kernel_cache.refresh(pkg, [cache])
    assert not list(cache.glob("*.nb?")) and kept.exists()
    fill()
    assert not kernel_cache.refresh(pkg, [cache])
    assert len(list(cache.glob("*.nb?"))) == 2
    (pkg / "leaf.py").write_text(LEAF.format(2))
    assert kernel_cache.refresh(pkg, [cache])
    assert not list(cache.glob("*.nb?")) and kept.exists()
    blocked = tmp_path / "blocked"
    blocked.mkdir()
    (blocked / "m.py").write_text("")
    (blocked / "__pycache__").write_text("a file where the folder would be")
    assert not kernel_cache.refresh(blocked, [])


def test_the_package_lists_every_folder_numba_caches_it_in(tmp_path, monkeypatch):
    """Each source folder's __pycache__ and its folder under NUMBA_CACHE_DIR (numba's own
    locator names it)."""
    from numba.core import caching, config

    monkeypatch.setattr(config, "CACHE_DIR", str(tmp_path))
    folders = kernel_cache.cache_folders()
    dem = kernel_cache.PACKAGE / "dem"
    assert dem / "__pycache__" in folders
    sub = caching.UserProvidedCacheLocator.get_suitable_cache_subpath(str(dem / "engine.py"))
    assert tmp_path / sub in folders
