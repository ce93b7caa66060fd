"""Progress bars on a terminal (stderr; none when stderr is not a terminal): simulated
time for a run, a count of units of work for the analysis, a fraction for settling."""

from __future__ import annotations

import sys
from contextlib import contextmanager

__all__ = ["time_bar", "WorkBar", "work_bar", "fraction_bar", "settling_progress"]


def time_bar(total: float, start: float, enabled: bool = True):
    """A bar over simulated time [s] from ``start`` to ``total``, or None."""
    if not enabled or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    # the rate (and so the ETA) of the last few updates: a run slows as its pack moves
    return tqdm(
        total=total,
        initial=start,
        unit="s",
        unit_scale=False,
        smoothing=0.05,
        bar_format="{l_bar}{bar}| t = {n:.4f}/{total:.4f} s [{elapsed}<{remaining}{postfix}]",
        file=sys.stderr,
    )


class WorkBar:
    """A bar for work counted in units whose total may be known only as the work goes."""

    def __init__(self, what: str, total: int = 1, unit: str = ""):
        from tqdm import tqdm

        self.bar = tqdm(
            total=total, unit=unit, desc=what, file=sys.stderr, leave=False, smoothing=0.1
        )

    def step(self, done: int, total: int) -> None:
        """``done`` of ``total`` units are finished."""
        self.bar.total = total
        self.bar.n = done
        self.bar.refresh()

    def fraction(self, done: float) -> None:
        """A fraction ``done`` (0 to 1) of the work is finished."""
        self.step(int(round(1000 * min(max(done, 0.0), 1.0))), 1000)

    def close(self) -> None:
        self.bar.close()


def work_bar(what: str, enabled: bool = True, total: int = 1, unit: str = "") -> WorkBar | None:
    """A :class:`WorkBar`, or None off a terminal."""
    return WorkBar(what, total, unit) if enabled and sys.stderr.isatty() else None


def fraction_bar(what: str, enabled: bool = True) -> WorkBar | None:
    """A :class:`WorkBar` shown in per mille: for work measured by a fraction (settling)."""
    return work_bar(what, enabled, total=1000, unit="‰")


@contextmanager
def settling_progress(enabled: bool = True):
    """The ``progress`` callback of :func:`packing.prepare_pack` (None off a terminal), its
    bar closed on leaving."""
    bar = fraction_bar("packing and settling", enabled)
    try:
        yield bar.fraction if bar else None
    finally:
        if bar:
            bar.close()
