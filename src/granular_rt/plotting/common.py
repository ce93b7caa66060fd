"""What the figures share."""

from __future__ import annotations

from pathlib import Path

__all__ = ["save_figure"]


def save_figure(fig, output: Path, dpi: int = 150) -> Path:
    """Save under a temporary name, close the figure, rename: a figure file is complete."""
    import matplotlib.pyplot as plt

    from ..atomic import atomic_path
    from ..errors import FileError

    output = Path(output)
    kinds = fig.canvas.get_supported_filetypes()
    if output.suffix.lstrip(".").lower() not in kinds:
        plt.close(fig)
        raise FileError(
            f"figure {output}: a figure is written as {', '.join('.' + k for k in sorted(kinds))}"
        )
    output.parent.mkdir(parents=True, exist_ok=True)
    try:
        with atomic_path(output) as tmp:
            fig.savefig(tmp, dpi=dpi)
    finally:
        plt.close(fig)
    return output
