"""When a run writes its records: every ``interval`` seconds of simulated time, on the DEM's
step grid, and at its end."""

from __future__ import annotations

__all__ = ["RecordSchedule"]


class RecordSchedule:
    """Record k is due at step round(k interval / dt), the last at ``end_step``.

    ``next``: the nominal index of the next record (the record count, except after a final
    record at an end between two nominal times).
    """

    def __init__(self, interval: float, dt: float, end_step: int):
        self.interval = float(interval)  # [s]
        self.dt = float(dt)  # [s]
        self.end_step = int(end_step)
        self.next = 0

    def step_of(self, k: int) -> int:
        """The step record k is due at."""
        return min(int(round(k * self.interval / self.dt)), self.end_step)

    @property
    def next_step(self) -> int:
        return self.step_of(self.next)

    def due(self, step: int) -> bool:
        return self.next_step <= step

    def restart_after(self, step: int) -> None:
        """Every record due at or before ``step`` has been written (a checkpoint's)."""
        k = max(0, int(step * self.dt / self.interval) - 1)
        while int(round(k * self.interval / self.dt)) <= step:
            k += 1
        self.next = k
