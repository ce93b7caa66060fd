"""Sequential deposition (Visscher and Bolsterli, Nature 239, 504, 1972): polydisperse
disks rained one by one onto a floor, each rolling down over the grains below it to a stable
pocket. A random, dense, force-free pack, the first stage of :mod:`.packing`; numba kernels
on a cell list."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["draw_diameters", "deposit", "deposit_pack"]


def draw_diameters(rng: np.random.Generator, n: int, d: float, p: float) -> np.ndarray:
    """n diameters uniform in [d(1-p), d(1+p)] [m]."""
    return d * (1.0 + p * (2.0 * rng.random(n) - 1.0))


# --------------------------------------------------------------------------------------------
# 1. sequential deposition


@njit(cache=True)
def _dx(a, b, width, periodic):
    d = a - b
    if periodic:
        d -= width * np.rint(d / width)
    return d


@njit(cache=True)
def _drop(x, y_from, r, exclude, pos, rad, head, nxt, ncx, ncy, cs, width, periodic, colmax):
    """Highest resting height (<= y_from) of a disk of radius r falling at x, ignoring grain
    ``exclude``; returns it and the support index (-1 for the floor)."""
    best_y = r
    best_j = -1
    cx = min(max(int(x / cs), 0), ncx - 1)
    top = 0.0
    for o in range(-1, 2):
        kx = cx + o
        if periodic:
            kx %= ncx
        elif kx < 0 or kx >= ncx:
            continue
        top = max(top, colmax[kx])
    row = min(int(min(top, y_from) / cs) + 1, ncy - 1)
    while row >= 0:
        if (row + 1) * cs + 2.0 * cs <= best_y:
            break
        for o in range(-1, 2):
            kx = cx + o
            if periodic:
                kx %= ncx
            elif kx < 0 or kx >= ncx:
                continue
            j = head[row * ncx + kx]
            while j >= 0:
                dx = _dx(x, pos[j, 0], width, periodic)
                rr = r + rad[j]
                if abs(dx) < rr and j != exclude:
                    yc = pos[j, 1] + math.sqrt(rr * rr - dx * dx)
                    if yc <= y_from + 1e-12 * rr and yc > best_y:
                        best_y = yc
                        best_j = j
                j = nxt[j]
        row -= 1
    return best_y, best_j


@njit(cache=True)
def _roll(x, y, r, j, s, pos, rad, head, nxt, ncx, ncy, cs, width, periodic):
    """Roll a disk resting on grain j in direction s (+1: towards +x) until it meets an
    obstacle. Returns (x, y, kind, k): kind 0 = grain k, 1 = wall, 2 = floor, 3 = fell off j
    (at the height of j's centre)."""
    xj = pos[j, 0]
    yj = pos[j, 1]
    big_r = r + rad[j]
    theta = math.atan2(_dx(x, xj, width, periodic), y - yj)  # angle from the vertical
    end = s * 0.5 * math.pi
    best = s * (end - theta)  # remaining angle to roll
    kind = 3
    hit = -1
    # side walls: centre x = r or x = width - r
    if not periodic:
        wall_x = width - r if s > 0 else r
        c = (wall_x - xj) / big_r
        if abs(c) <= 1.0:
            phi = math.asin(c)
            adv = s * (phi - theta)
            if 1e-12 < adv < best:
                best = adv
                kind = 1
    # floor: centre y = r
    c = (r - yj) / big_r
    if abs(c) <= 1.0:
        phi = s * math.acos(c)
        adv = s * (phi - theta)
        if 1e-12 < adv < best:
            best = adv
            kind = 2
    cx = min(max(int(xj / cs), 0), ncx - 1)
    cy = min(max(int(yj / cs), 0), ncy - 1)
    for oy in range(-2, 3):
        ky = cy + oy
        if ky < 0 or ky >= ncy:
            continue
        for ox in range(-2, 3):
            kx = cx + ox
            if periodic:
                kx %= ncx
            elif kx < 0 or kx >= ncx:
                continue
            k = head[ky * ncx + kx]
            while k >= 0:
                if k != j:
                    ex = _dx(pos[k, 0], xj, width, periodic)
                    ey = pos[k, 1] - yj
                    dist = math.sqrt(ex * ex + ey * ey)
                    rk = r + rad[k]
                    if 0.0 < dist < big_r + rk:
                        a = (big_r * big_r - rk * rk + dist * dist) / (2.0 * dist)
                        h2 = big_r * big_r - a * a
                        if h2 >= 0.0:
                            h = math.sqrt(h2)
                            for sign in (-1.0, 1.0):
                                px = (a * ex - sign * h * ey) / dist
                                py = (a * ey + sign * h * ex) / dist
                                phi = math.atan2(px, py)
                                adv = s * (phi - theta)
                                if 1e-12 < adv < best:
                                    best = adv
                                    kind = 0
                                    hit = k
                k = nxt[k]
    phi = theta + s * best
    if kind == 3:
        phi = end
    nx_ = xj + big_r * math.sin(phi)
    if periodic:
        nx_ -= width * math.floor(nx_ / width)
    return nx_, yj + big_r * math.cos(phi), kind, hit


@njit(cache=True)
def deposit(radii, x_random, side_random, width, periodic, height_target, cs, ncy):
    """Rain disks of the given radii, one by one, onto a floor at y = 0.

    Each disk falls at x = x_random[i] * width, rolls over the disks it meets and stops in
    the first stable pocket (two supports on either side of its centre, or a support and a
    wall, or the floor). ``side_random`` breaks ties for a disk landing dead on top of
    another. Stops after all disks or once every column's surface reaches
    ``height_target`` [m] (<= 0: no target). Returns (positions, number placed).
    """
    n = radii.size
    ncx = max(1, int(width / cs))
    cs_x = width / ncx
    pos = np.zeros((n, 2))
    head = -np.ones(ncx * ncy, dtype=np.int64)
    nxt = -np.ones(n, dtype=np.int64)
    colmax = np.zeros(ncx)
    placed = 0
    for i in range(n):
        r = radii[i]
        x = r + x_random[i] * (width - 2.0 * r)
        if periodic:
            x = x_random[i] * width
        y, j = _drop(
            x, 1e300, r, -1, pos, radii, head, nxt, ncx, ncy, cs_x, width, periodic, colmax
        )
        for _ in range(10000):
            if j < 0:
                break
            dx = _dx(x, pos[j, 0], width, periodic)
            s = 1.0 if dx > 0.0 else -1.0
            if dx == 0.0:
                s = 1.0 if side_random[i] > 0.5 else -1.0
            x, y, kind, k = _roll(
                x, y, r, j, s, pos, radii, head, nxt, ncx, ncy, cs_x, width, periodic
            )
            if kind == 1 or kind == 2:
                break
            if kind == 3:
                y, j = _drop(
                    x, y, r, j, pos, radii, head, nxt, ncx, ncy, cs_x, width, periodic, colmax
                )
                continue
            # resting on j and k: stable if the centre lies between them
            dj = _dx(pos[j, 0], x, width, periodic)
            dk = _dx(pos[k, 0], x, width, periodic)
            if dj * dk <= 0.0:
                break
            j = k
        row = int(y / cs_x)
        if row >= ncy:
            raise ValueError("deposition grid too short: raise the height bound")
        cx = min(max(int(x / cs_x), 0), ncx - 1)
        pos[i, 0] = x
        pos[i, 1] = y
        c = row * ncx + cx
        nxt[i] = head[c]
        head[c] = i
        colmax[cx] = max(colmax[cx], y + r)
        placed = i + 1
        if height_target > 0.0 and colmax.min() >= height_target:
            break
    return pos[:placed], placed


def deposit_pack(
    rng: np.random.Generator,
    *,
    width: float,
    d: float,
    p: float,
    height: float | None = None,
    n_grains: int | None = None,
    periodic: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """A sedimented pack on a floor at y = 0 [m]: either ``n_grains`` grains, or grains up to
    ``height`` (those reaching above it are removed, leaving a flat top).

    Returns (positions (N, 2), diameters (N,)).
    """
    if (height is None) == (n_grains is None):
        raise ValueError("give exactly one of height, n_grains")
    if n_grains is None:
        # generous upper bound: random packs of disks are denser than 0.75
        n_max = int(1.2 * width * height / (0.75 * math.pi * (d * (1 - p)) ** 2 / 4)) + 10
    else:
        n_max = int(n_grains)
    diam = draw_diameters(rng, n_max, d, p)
    x_random = rng.random(n_max)
    side_random = rng.random(n_max)
    cs = d * (1.0 + p)  # cell side: the largest diameter
    total_area = float(np.sum(np.pi * diam**2 / 4))
    h_bound = total_area / (0.5 * width) + (height or 0.0) + 10 * cs
    ncy = int(h_bound / cs) + 4
    pos, placed = deposit(
        0.5 * diam,
        x_random,
        side_random,
        width,
        periodic,
        float(height) if height is not None else -1.0,
        cs,
        ncy,
    )
    diam = diam[:placed]
    if height is not None:
        keep = pos[:, 1] + 0.5 * diam <= height
        pos, diam = pos[keep], diam[keep]
    # number grains row by row (rows one diameter high): neighbours are close in memory,
    # which keeps the force loop in cache and chunk-crossing pairs rare
    order = np.lexsort((pos[:, 0], np.floor(pos[:, 1] / d)))
    return np.ascontiguousarray(pos[order]), diam[order]


# --------------------------------------------------------------------------------------------
# 2. settling with the DEM
