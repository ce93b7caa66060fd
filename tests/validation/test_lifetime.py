"""How long a detachment front lasts (granular_rt.analysis.lifetime), on front histories of
known ending: a plug's fall, a break-through, a lost front, one that outlives the run."""

import csv

import numpy as np
import pytest

from granular_rt.analysis import lifetime
from granular_rt.analysis.front import top_empties
from granular_rt.analysis.spectra import AnalysisError
from granular_rt.cli import main
from granular_rt.io import write_atomic
from granular_rt.testing import profile_dataset

D = 140e-6
TIMES = np.round(np.arange(0, 0.2501, 0.005), 6)  # records every 5 ms


def history(rise_d, kept=None):
    """The front's height [m] from its rise in d, at the kept records (default: all)."""
    kept = TIMES[: len(rise_d)] if kept is None else kept
    return kept, 0.01 + np.asarray(rise_d, dtype=float) * D


def rising(n, rate_d=0.5, sink_d=0.0):
    """A front that first sinks by sink_d over 8 records (the base dilating), then rises."""
    r = rate_d * np.arange(n, dtype=float)
    r[:8] = -np.linspace(0, sink_d, 8)
    return r


def test_a_front_that_keeps_rising_lasts_to_the_run_s_end():
    kept, h = history(rising(TIMES.size, sink_d=8.0))  # sinks 8 d first: not a fall
    last, reason, highest = lifetime.front_lifetime(TIMES, kept, h, D)
    assert reason == lifetime.RUN_END
    assert last == pytest.approx(0.25)
    assert highest == pytest.approx(0.5 * (TIMES.size - 1), rel=1e-9)


def test_a_plug_sliding_down_ends_the_front_before_it_falls_back():
    """Rises 0.5 d a record to 15 d (0.15 s), then falls 1.2 d a record: the first record
    more than 5 d below 15 d is the fifth after (10.2 d at 0.175 s), the last before it 0.17 s."""
    r = np.concatenate([rising(31), 15.0 - 1.2 * np.arange(1, 21)])
    kept, h = history(r)
    last, reason, highest = lifetime.front_lifetime(TIMES, kept, h, D)
    assert reason == lifetime.FELL_BACK
    assert last == pytest.approx(0.17)
    assert highest == pytest.approx(15.0)


def test_a_dip_at_one_record_is_not_a_fall():
    """A dense blob under the front: 6 d down at one record, back at the next."""
    r = rising(TIMES.size)
    r[20] -= 6.0
    kept, h = history(r)
    assert lifetime.front_lifetime(TIMES, kept, h, D)[1] == lifetime.RUN_END
    # down at the run's last two records: a fall, ended before it
    r = rising(TIMES.size)
    r[-2:] -= 12.0
    last, reason, _ = lifetime.front_lifetime(TIMES, *history(r), D)
    assert (reason, last) == (lifetime.FELL_BACK, pytest.approx(0.24))


def test_a_break_through_ends_the_front_before_the_jump():
    r = rising(TIMES.size)
    r[30:] += 40.0  # bubbles reach the top: the front jumps 40.5 d at 0.15 s
    kept, h = history(r)
    last, reason, _ = lifetime.front_lifetime(TIMES, kept, h, D)
    assert (reason, last) == (lifetime.BROKE_THROUGH, pytest.approx(0.145))
    # a jump below the threshold is a finger leaving, not an end
    r = rising(TIMES.size)
    r[30:] += 20.0
    assert lifetime.front_lifetime(TIMES, *history(r), D)[1] == lifetime.RUN_END


def test_a_front_lost_ends_at_the_last_record_that_had_one():
    kept, h = history(rising(21))  # records to 0.1 s only: later ones dropped
    last, reason, _ = lifetime.front_lifetime(TIMES, kept, h, D)
    assert (reason, last) == (lifetime.LOST, pytest.approx(0.1))
    # a record missing in between ends it too (the band left the cell there)
    keep = np.ones(TIMES.size, bool)
    keep[12] = False
    kept, h = history(rising(TIMES.size)[keep], TIMES[keep])
    assert lifetime.front_lifetime(TIMES, kept, h, D)[:2] == (pytest.approx(0.055), lifetime.LOST)


def test_a_pack_whose_top_empties_ends_the_front_before_that_record():
    """A front rising steadily under a pack whose top empties at 0.12 s (it has left the
    lid): the front's last record is 0.115 s, whatever the front does after; a top that
    empties only after the run's end changes nothing."""
    kept, h = history(rising(TIMES.size))
    last, reason, highest = lifetime.front_lifetime(TIMES, kept, h, D, top_empties=0.12)
    assert (reason, last) == (lifetime.TOP_EMPTIED, pytest.approx(0.115))
    assert highest == pytest.approx(0.5 * 23, rel=1e-9)
    # an earlier end wins: a break-through at 0.1 s
    r = rising(TIMES.size)
    r[20:] += 40.0
    assert lifetime.front_lifetime(TIMES, *history(r), D, top_empties=0.12)[:2] == (
        pytest.approx(0.095),
        lifetime.BROKE_THROUGH,
    )
    assert lifetime.front_lifetime(TIMES, kept, h, D, top_empties=0.3)[1] == lifetime.RUN_END


def test_a_profiles_file_s_top_emptying_ends_its_front(tmp_path):
    """lifetime_row and living_window read when the pack's top emptied from the profiles'
    attribute (as grt profiles writes it)."""
    import xarray as xr

    path = profiles_file(tmp_path / "p.nc", rising(TIMES.size), TIMES, 0)
    with xr.open_dataset(path) as ds:
        ds = ds.load()
    ds.attrs["pack_top_empties"] = 0.2
    row = lifetime.lifetime_row(ds, "fluid~air_viscosity~18_diameter~140_seed~0")
    assert (row["reason"], row["front_ends_s"]) == (lifetime.TOP_EMPTIED, pytest.approx(0.195))
    assert lifetime.living_window(ds).end == pytest.approx(0.195)


def test_bad_thresholds_and_empty_histories_are_refused():
    kept, h = history(rising(10))
    with pytest.raises(AnalysisError, match="must be > 0"):
        lifetime.front_lifetime(TIMES, kept, h, D, fall=0)
    with pytest.raises(AnalysisError, match="no record"):
        lifetime.front_lifetime(TIMES, [], [], D)


def test_the_pack_s_top_empties_when_its_top_band_holds_less_than_half():
    """A pack of 0.8 in the rows 100-150 d, whose top 20 d lose 0.1 a record from 0.02 s:
    under half (0.4) at the record at which they hold 0.3 (0.04 s), and never if they keep
    0.5."""
    y = (np.arange(160) + 0.5) * D
    times = np.round(np.arange(0, 0.1001, 0.005), 6)
    s = np.zeros((times.size, y.size))
    s[:, 100:150] = 0.8
    top = (y > y[149] - 20 * D) & (y < 150 * D)
    for i, t in enumerate(times):
        s[i, top] = max(0.8 - 0.1 * max(round((t - 0.015) / 0.005), 0), 0.0)
    assert top_empties(times, y, s, 0.8, D) == pytest.approx(0.04)
    s[:, top] = np.maximum(s[:, top], 0.5)
    assert np.isnan(top_empties(times, y, s, 0.8, D))


def profiles_file(path, rise_d, kept, seed):
    """A profiles.nc as grt profiles writes it: the kept records, the dropped ones listed."""
    rho = np.full((len(kept), 32), 0.4)
    ds = profile_dataset(rho, kept, D, D, periodic=False)
    height = 0.01 + np.asarray(rise_d, dtype=float) * D
    ds["front_height"] = ("time", height, {"units": "m"})
    dropped = [t for t in TIMES if not np.isclose(kept, t).any()]
    ds.attrs.update(
        seed=seed, fluid="air", dropped_times=", ".join(f"{t:.6g}" for t in dropped) or "none"
    )
    return write_atomic(ds, path)


def test_grt_fronts_writes_a_row_per_run_and_a_line_per_point(tmp_path):
    name = "fluid~air_viscosity~18_diameter~140_seed~{}"
    a = profiles_file(tmp_path / f"{name.format(0)}.nc", rising(21), TIMES[:21], 0)
    b = profiles_file(tmp_path / f"{name.format(1)}.nc", rising(TIMES.size), TIMES, 1)
    out = tmp_path / "tables" / "fronts.csv"
    assert main(["fronts", str(a), str(b), "-o", str(out)]) == 0
    rows = list(csv.DictReader(out.open()))
    assert [(r["seed"], r["reason"]) for r in rows] == [("0", "lost"), ("1", "the run's end")]
    assert [float(r["front_ends_s"]) for r in rows] == pytest.approx([0.1, 0.25])
    md = out.with_suffix(".md").read_text()
    # the band (a uniform 0.4) is filled from the first record; the mean end is a lower
    # bound where a seed outlived its run
    row = "| fluid~air_viscosity~18_diameter~140 | 2 | 0, 0 | >0.175 (0.1-0.25) | 0.1, >0.25 |"
    assert row in md
    assert main(["fronts", str(a), "-o", str(tmp_path / "fronts.txt")]) == 2
