"""granular_rt.state and granular_rt.schedule: what a checkpoint holds, when records are due."""

import numpy as np
import pytest

from granular_rt.errors import FileError
from granular_rt.schedule import RecordSchedule
from granular_rt.state import capture, restore


class Component:
    CHECKPOINT_STATE = ("x", "count", "previous")

    def __init__(self):
        self.x = np.arange(3.0)
        self.count = np.int64(4)
        self.previous = None
        self._workspace = np.zeros(1000)  # scratch: not declared, not saved


def test_only_the_declared_state_is_captured_and_restored():
    a = Component()
    arrays, scalars = {}, {}
    capture(a, "c", arrays, scalars)
    assert list(arrays) == ["c/x"] and scalars == {"c": {"count": 4, "previous": None}}
    assert type(scalars["c"]["count"]) is int  # (plain, for JSON)
    b = Component()
    b.x[:] = -1
    b.count = 0
    restore(b, "c", {**arrays, "c/_workspace": np.ones(2)}, scalars)
    assert np.array_equal(b.x, a.x) and b.count == 4 and b._workspace.size == 1000


def test_an_undeclared_or_uncapturable_state_is_refused():
    class Plain:
        pass

    with pytest.raises(TypeError, match="declares no CHECKPOINT_STATE"):
        capture(Plain(), "p", {}, {})
    c = Component()
    c.previous = [1, 2]
    with pytest.raises(TypeError, match="Component.previous: a list cannot be checkpointed"):
        capture(c, "c", {}, {})
    with pytest.raises(FileError, match="ck.npz: holds no c/x"):
        restore(Component(), "c", {}, {"c": {"count": 1, "previous": None}}, "ck.npz")


def test_records_fall_on_the_step_grid_and_the_end():
    s = RecordSchedule(interval=0.005, dt=3e-4, end_step=100)  # 0.03 s
    assert [s.step_of(k) for k in range(8)] == [0, 17, 33, 50, 67, 83, 100, 100]
    s.restart_after(50)  # a checkpoint at step 50: records 0-3 are written
    assert s.next == 4 and s.next_step == 67 and not s.due(66) and s.due(67)
    s.restart_after(0)
    assert s.next == 1
