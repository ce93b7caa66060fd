"""granular_rt.atomic: a file appears complete or not at all."""

import os
import stat

import numpy as np
import pytest

from granular_rt.atomic import atomic_path, write_text


def test_a_finished_write_appears_with_the_usual_mode_and_no_temporary(tmp_path):
    target = tmp_path / "table.md"
    write_text(target, "| a |\n")
    assert target.read_text() == "| a |\n"
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~umask
    assert sorted(p.name for p in tmp_path.iterdir()) == ["table.md"]


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "pack.npz"
    np.savez(target, x=np.arange(3))
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        assert tmp.name.startswith(".pack.") and tmp.name.endswith(".tmp.npz")
        np.savez(tmp, x=np.arange(5))  # (keeps the name: it ends in .npz)
        raise RuntimeError("stopped half-way")
    assert np.load(target)["x"].size == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pack.npz"]


def test_two_writers_of_one_file_never_share_a_temporary(tmp_path):
    target = tmp_path / "fields.nc"
    with atomic_path(target) as a, atomic_path(target) as b:
        assert a != b
        a.write_text("first")
        b.write_text("second")
    # (the inner block renames first, the outer one last: its whole content wins)
    assert target.read_text() == "first"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fields.nc"]
