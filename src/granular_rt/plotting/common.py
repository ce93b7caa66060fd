"""What the figures share."""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["save_figure"]


def save_figure(fig, output: Path, dpi: int = 150) -> Path:
    """Save under a temporary name, close the figure, rename: a figure file is complete."""
    import matplotlib.pyplot as plt

    from ..io import FileError

    output = Path(output)
    kinds = fig.canvas.get_supported_filetypes()
    if output.suffix.lstrip(".").lower() not in kinds:
        plt.close(fig)
        raise FileError(f"-o {output}: a figure is written as "
                        f"{', '.join('.' + k for k in sorted(kinds))}")
    output.parent.mkdir(parents=True, exist_ok=True)
    tmp = output.with_name(f".{output.stem}.tmp{output.suffix}")
    fig.savefig(tmp, dpi=dpi)
    plt.close(fig)
    os.replace(tmp, output)
    return output
