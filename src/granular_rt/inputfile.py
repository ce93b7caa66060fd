"""An input file is a regular file of bounded size: a FIFO, a device, a socket or a
directory given where a file is read is refused before it is opened (opening a FIFO waits
for a writer; /dev/zero never ends)."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from .errors import FileError

__all__ = ["check_input_file"]


def check_input_file(path, what: str, max_bytes: int | None = None, error=FileError) -> Path:
    """``path`` if it is an existing regular file (of at most ``max_bytes``); ``error``
    (a FileError or a ConfigError) naming it and ``what`` was expected otherwise."""
    path = Path(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise error(f"{path}: no such file ({what} expected)") from None
    except OSError as exc:
        raise error(f"{path}: cannot be read ({exc.strerror}; {what} expected)") from None
    if stat.S_ISDIR(st.st_mode):
        raise error(f"{path}: a directory, not a file ({what} expected)")
    if not stat.S_ISREG(st.st_mode):
        raise error(f"{path}: not a regular file (a pipe or a device; {what} expected)")
    if max_bytes is not None and st.st_size > max_bytes:
        raise error(
            f"{path}: {st.st_size / 2**20:.3g} MiB, more than {what} can be "
            f"({max_bytes / 2**20:.3g} MiB at most)"
        )
    return path
