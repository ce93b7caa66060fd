"""numba's on-disk cache of the compiled kernels, kept in step with the package's source.

numba checks a cached function against its own source file only: a kernel that calls a
kernel of another file (``stepping.advance`` calls ``integrate.kick_drift``) keeps running
the old callee after that file is edited, silently (numba's "Cache invalidation" caveat).
So, once per process, :func:`refresh` compares a digest of every source file of the package
with the one the cache was filled under and, where they differ, deletes the package's
cached kernels (``*.nbi``, ``*.nbc``) from every folder numba may keep them in; they are
compiled again on first use. An installed, unedited package costs one digest (~2 ms).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

__all__ = ["refresh", "source_digest", "cache_folders"]

PACKAGE = Path(__file__).resolve().parent
#: the digest of the source the cache was filled under, in the package's own __pycache__
STAMP = "granular-rt-sources.sha256"


def source_digest(package: Path = PACKAGE) -> str:
    """SHA-256 over the package's ``*.py`` files (names and contents, in name order)."""
    h = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        h.update(path.relative_to(package).as_posix().encode())
        h.update(b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


def cache_folders(package: Path = PACKAGE) -> list[Path]:
    """The folders numba may cache the package's kernels in: each source folder's
    ``__pycache__``, and its folder under ``NUMBA_CACHE_DIR`` and the user-wide cache."""
    from numba.core import caching, config

    roots = [Path(config.CACHE_DIR)] if config.CACHE_DIR else []
    try:
        roots.append(Path(caching.AppDirs(appname="numba", appauthor=False).user_cache_dir))
    except AttributeError:  # (a numba without the user-wide locator's helper)
        pass
    folders = []
    for source in sorted({p.parent for p in package.rglob("*.py")}):
        folders.append(source / "__pycache__")
        sub = caching.UserProvidedCacheLocator.get_suitable_cache_subpath(str(source / "x.py"))
        folders += [root / sub for root in roots]
    return folders


def refresh(package: Path = PACKAGE, folders: list[Path] | None = None) -> bool:
    """Delete the package's cached kernels if its source changed since the cache was
    filled; returns whether it did. Does nothing where the package's ``__pycache__``
    cannot be written (an installed package is not edited in place, and a reinstall
    gives every file a new time stamp, which numba does see)."""
    stamp = package / "__pycache__" / STAMP
    digest = source_digest(package)
    try:
        if stamp.read_text().strip() == digest:
            return False
    except OSError:
        pass
    try:
        stamp.parent.mkdir(exist_ok=True)
        tmp = stamp.with_name(f"{STAMP}.{os.getpid()}.tmp")
        tmp.write_text(digest + "\n")
    except OSError:
        return False
    for folder in cache_folders(package) if folders is None else folders:
        for pattern in ("*.nbi", "*.nbc"):
            for path in folder.glob(pattern):
                path.unlink(missing_ok=True)
    os.replace(tmp, stamp)
    return True
