"""When the fluid is solved and what the grains feel in between: the coupling interval's
controller and the seepage force's predictor (:class:`granular_rt.coupling.FluidCoupling`
holds one of each)."""

from __future__ import annotations

import math

import numpy as np

from .config import PREDICTORS
from .seepage import N_FIELDS, max_speed2

__all__ = [
    "IntervalController",
    "ForcePredictor",
    "DEFAULT_FORCE_CHANGE",
    "TOLERANCE_PER_FORCE_CHANGE",
]

# default bounds of the seepage-force change between solves [buoyant weight], by predictor
# and fluid, measured against a solve at every step (benchmarks/coupling_interval.py, six
# seeds; docs/fluid.md). Holding the force: in a 0.9 mPa s liquid 0.01 slows a creeping
# pack by 8 +- 2 %, 0.003 by 0.7 +- 1.8 %; in air 0.01 costs 0.8 +- 0.2 %. Following its
# trend, the bound applies to the departure from the trend: see docs/fluid.md.
DEFAULT_FORCE_CHANGE = {
    ("hold", "gas"): 0.01,
    ("hold", "liquid"): 0.003,
    ("trend", "gas"): 0.03,
    ("trend", "liquid"): 0.003,
}


#: the pressure solves' relative residual per unit of the force-change bound: the CG stops
#: where the seepage force's error is a small part of the error the coupling accepts
#: between solves. Measured against solves to 1e-12 (1e-9 in the gas) from the warm start of
#: a run, in the 400 d benchmark cell at 0.02-0.05 s and the 60 d accuracy cell: at this
#: ratio the force's error is <= 4.7 % of the bound in the liquid (1e-5) and <= 0.33 % in
#: air (1e-4) at its largest over the occupied cells, <= 0.1 % RMS (docs/fluid.md)
TOLERANCE_PER_FORCE_CHANGE = 1.0 / 300.0


def coupling_bounds(
    predictor: str, compressible: bool, max_force_change: float | None, rtol: float | None
) -> tuple[float, float]:
    """The seepage-force change bound [buoyant weight] and the pressure solves' relative
    residual [1]: those given, or the measured defaults (:data:`DEFAULT_FORCE_CHANGE` by
    predictor and fluid, and the bound times :data:`TOLERANCE_PER_FORCE_CHANGE`)."""
    if max_force_change is None:
        max_force_change = DEFAULT_FORCE_CHANGE[predictor, "gas" if compressible else "liquid"]
    if rtol is None:
        rtol = max_force_change * TOLERANCE_PER_FORCE_CHANGE
    return float(max_force_change), float(rtol)


class ForcePredictor:
    """The seepage force between two solves: held (plus the grains' linearised self-drag),
    or following its per-grain ``trend`` over the last interval.

    ``fields`` (n_cells, 5) is what the grains gather at a solve
    (:func:`granular_rt.seepage.seepage_force`): the force density g at the last solve
    [N/m3] (x, y; ``previous``), the self-drag density [Pa s/m2] and g's rate of change over
    the last interval [N/m3/s] (x, y; ``rate``, zero holding the force). ``previous`` and
    ``rate`` are views of it (None before the first solve).
    """

    CHECKPOINT_STATE = ("previous", "rate")

    def __init__(self, mode: str, n_cells: int = 0):
        if mode not in PREDICTORS:
            raise ValueError(f"coupling predictor {mode!r}: must be one of {list(PREDICTORS)}")
        self.mode = mode
        self.fields = np.zeros((n_cells, N_FIELDS))
        self.started = False

    @property
    def previous(self):
        return self.fields[:, 0:2] if self.started else None

    @previous.setter
    def previous(self, value) -> None:
        self.started = value is not None
        if value is not None:
            self.fields[:, 0:2] = value

    @property
    def rate(self):
        return self.fields[:, 3:5] if self.started else None

    @rate.setter
    def rate(self, value) -> None:
        if value is not None:
            self.fields[:, 3:5] = value


class IntervalController:
    """DEM steps until the next fluid solve: ``fixed``, or the largest that keeps (a) the
    fastest grain's travel below ``max_travel`` d and (b) the change of the seepage force
    density between solves (RMS over the grains) below ``max_force_change`` of the grains'
    buoyant weight density
    (adapting the last interval by the last change, at most doubling it), at most
    ``max_interval``."""

    CHECKPOINT_STATE = ("interval", "last_interval", "steps_since_solve", "reason", "force_change")

    def __init__(
        self, fixed: int | None, max_travel: float, max_force_change: float, max_interval: int
    ):
        if fixed is not None and fixed < 1:
            raise ValueError(f"coupling interval {fixed}: must be >= 1 DEM step")
        self.fixed = fixed
        self.max_travel = float(max_travel)  # [d]
        self.max_force_change = float(max_force_change)  # [buoyant weight density]
        self.max_interval = int(max_interval)
        self.interval = fixed if fixed is not None else 1
        self.last_interval = 1
        self.steps_since_solve = 0
        self.reason = "fixed" if fixed is not None else "start"
        self.force_change = 0.0  # the last measured change [buoyant weight density]

    @property
    def adaptive(self) -> bool:
        return self.fixed is None

    def measured(self, force_change: float) -> None:
        """The force change the last solve found (with the trend: the departure from it)."""
        self.force_change = float(force_change)

    def choose(self, dem, n_solves: int) -> None:
        """The next interval, from the grains' speeds now and the last force change."""
        if self.fixed is not None:
            self.interval = self.fixed
            return
        dt = dem.dt
        speed = math.sqrt(float(max_speed2(dem.vel)))
        by_travel = (self.max_travel * dem.d_ref / (speed * dt)) if speed > 0 else math.inf
        if n_solves == 0:  # no change measured yet
            by_force = math.inf
        else:
            ratio = self.max_force_change / self.force_change if self.force_change > 0 else 2.0
            by_force = self.last_interval * min(2.0, ratio)
        n = min(by_travel, by_force, float(self.max_interval))
        self.interval = max(1, int(n))
        self.reason = (
            "grain travel" if n == by_travel else "force change" if n == by_force else "maximum"
        )

    def steps_to_solve(self, left: int) -> int:
        """How many of ``left`` steps to take before the next solve (or all of them)."""
        return min(self.interval - self.steps_since_solve, left)

    def stepped(self, n: int) -> bool:
        """``n`` steps were taken; whether a solve is due now (then the count restarts)."""
        self.steps_since_solve += n
        if self.steps_since_solve < self.interval:
            return False
        self.last_interval = self.steps_since_solve
        self.steps_since_solve = 0
        return True
