"""The cell-centred pressure grid and its faces.

Cells are indexed ``c = j * nx + i`` (i along x, j along y; arrays shaped (ny, nx) flatten to
this order). Cell (i, j) spans [i dx, (i+1) dx] x [j dy, (j+1) dy]. A face joins two cells,
``lo`` (west/south) and ``hi`` (east/north); with ``periodic_x`` the x-faces wrap around, and
the walls of a closed cell are not faces at all (zero normal flux is built in).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

__all__ = ["PressureGrid"]


@dataclass(frozen=True)
class PressureGrid:
    """A uniform cell-centred grid over the box [0, width] x [0, height].

    nx, ny : cell counts; dx, dy : cell sizes [m]; periodic_x : x-faces wrap around.
    Faces: ``face_lo``, ``face_hi`` (cell indices), ``face_axis`` (0: normal along x, 1: y),
    ``face_h`` (centre-to-centre distance [m]) and ``face_len`` (face length [m]).
    """

    nx: int
    ny: int
    dx: float
    dy: float
    periodic_x: bool = False

    def __post_init__(self):
        if self.nx < 1 or self.ny < 1:
            raise ValueError(
                f"pressure grid needs at least one cell per axis, got {self.nx} x {self.ny}"
            )
        if self.periodic_x and self.nx < 3:
            raise ValueError(f"a periodic pressure grid needs nx >= 3, got {self.nx}")

    @cached_property
    def _faces(self) -> tuple[np.ndarray, ...]:
        """(lo, hi, axis, h, len), made once on first use (a grid's shape alone is cheap:
        the checks before a run weigh it before any array exists)."""
        idx = np.arange(self.nx * self.ny, dtype=np.int64).reshape(self.ny, self.nx)
        if self.periodic_x:
            xlo, xhi = idx.ravel(), np.roll(idx, -1, axis=1).ravel()
        else:
            xlo, xhi = idx[:, :-1].ravel(), idx[:, 1:].ravel()
        ylo, yhi = idx[:-1, :].ravel(), idx[1:, :].ravel()
        nfx, nfy = xlo.size, ylo.size
        return (
            np.concatenate([xlo, ylo]),
            np.concatenate([xhi, yhi]),
            np.concatenate([np.zeros(nfx, np.int64), np.ones(nfy, np.int64)]),
            np.concatenate([np.full(nfx, self.dx), np.full(nfy, self.dy)]),
            np.concatenate([np.full(nfx, self.dy), np.full(nfy, self.dx)]),
        )

    face_lo = property(lambda self: self._faces[0])
    face_hi = property(lambda self: self._faces[1])
    face_axis = property(lambda self: self._faces[2])
    face_h = property(lambda self: self._faces[3])
    face_len = property(lambda self: self._faces[4])

    @classmethod
    def for_box(cls, width: float, height: float, cell: float, periodic_x: bool = False):
        """The grid whose cells are closest to ``cell`` [m] while tiling the box exactly."""
        nx = max(3 if periodic_x else 1, int(round(width / cell)))
        ny = max(1, int(round(height / cell)))
        return cls(nx, ny, width / nx, height / ny, periodic_x)

    @property
    def n_cells(self) -> int:
        return self.nx * self.ny

    @property
    def cell_area(self) -> float:
        return self.dx * self.dy

    @property
    def width(self) -> float:
        return self.nx * self.dx

    @property
    def height(self) -> float:
        return self.ny * self.dy

    @property
    def x(self) -> np.ndarray:
        """Cell-centre x coordinates [m]."""
        return (np.arange(self.nx) + 0.5) * self.dx

    @property
    def y(self) -> np.ndarray:
        """Cell-centre y coordinates [m]."""
        return (np.arange(self.ny) + 0.5) * self.dy
