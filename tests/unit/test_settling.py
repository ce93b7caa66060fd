"""granular_rt.analysis.settling: whether a window scan's exponents stop moving as the
window's end moves out."""

import math

import pytest

from granular_rt.analysis.settling import settling_rows, write_settling

K = (0.3, 1.05)


def scan(values, errors, ends=(0.1, 0.13, 0.16, 0.2, 0.23), start=0.03, k=K, name="zeta"):
    return [
        (k, (start, e), {"status": "ok", name: v, f"{name}_stat": s})
        for e, v, s in zip(ends, values, errors, strict=True)
    ]


def row(rows, exponent="zeta", start=0.03, k=K):
    (r,) = [
        r
        for r in rows
        if r["exponent"] == exponent
        and r["t_start"] == start
        and (r["k_window_lo"], r["k_window_hi"]) == k
    ]
    return r


def test_an_exponent_that_drifts_then_stays_settles_where_it_stops():
    # shifts of -4, -3.6, -0.4, +0.2 errors of 0.05: it stops moving at the third end
    rows = settling_rows("g", scan([1.0, 0.8, 0.62, 0.60, 0.61], [0.05] * 5))
    r = row(rows)
    assert r["settled_from"] == 0.16
    assert r["shifts_in_stat"] == "-4.0, -3.6, -0.4, +0.2"
    assert r["verdict"].startswith("settled from 0.16 s")


def test_a_last_step_beyond_its_error_is_still_moving():
    r = row(settling_rows("g", scan([0.5, 0.5, 0.5, 0.5, 0.3], [0.05] * 5)))
    assert math.isnan(r["settled_from"])
    assert r["verdict"] == (
        "still moving at 0.23 s: the last step moves it by 4.0 statistical errors"
    )


def test_the_larger_of_two_errors_is_the_tolerance():
    # the step 0.60 -> 0.52 is 4 errors of the later fit (0.02), 0.8 of the earlier (0.1)
    r = row(settling_rows("g", scan([0.6, 0.52], [0.1, 0.02], ends=(0.2, 0.23))))
    assert r["settled_from"] == 0.2 and r["shifts_in_stat"] == "-0.8"


def test_an_undetermined_value_breaks_the_run_and_at_the_end_it_decides():
    mid = row(
        settling_rows("g", scan([0.6, math.nan, 0.6, 0.6], [0.05] * 4, ends=(0.1, 0.13, 0.16, 0.2)))
    )
    assert mid["settled_from"] == 0.16 and mid["values"] == "0.600, -, 0.600, 0.600"
    last = row(settling_rows("g", scan([0.6, 0.6, math.nan], [0.05] * 3, ends=(0.1, 0.13, 0.16))))
    assert math.isnan(last["settled_from"]) and "undetermined at the last end" in last["verdict"]


def test_windows_are_compared_only_within_one_start_and_k_window():
    data = (
        scan([0.6, 0.6], [0.05] * 2, ends=(0.2, 0.23))
        + scan([0.9, 0.3], [0.05] * 2, ends=(0.2, 0.23), start=0.05)
        + scan([0.9, 0.9], [0.05] * 2, ends=(0.2, 0.23), k=(0.2, 1.05))
        + [(K, (0.03, 0.16), {"status": "failed", "reasons": "no fit"})]
        + [(K, None, {"status": "ok", "zeta": 5.0, "zeta_stat": 0.01})]
    )
    rows = settling_rows("g", data)
    assert row(rows)["t_ends"] == "0.2, 0.23" and row(rows)["settled_from"] == 0.2
    assert math.isnan(row(rows, start=0.05)["settled_from"])
    assert row(rows, k=(0.2, 1.05))["settled_from"] == 0.2
    assert {r["exponent"] for r in rows} == {"zeta", "z", "kappa", "beta", "zeta_s"}
    # the exponents the scan did not hold are undetermined, never settled
    assert math.isnan(row(rows, "z")["settled_from"])


def test_one_window_has_nothing_to_compare(tmp_path):
    rows = settling_rows("g", scan([0.6], [0.05], ends=(0.23,)))
    assert row(rows)["verdict"] == "one window: nothing to compare"
    csv, md = write_settling(tmp_path / "s.csv", rows)
    assert csv.read_text().splitlines()[0].startswith("group,exponent,k_window_lo")
    assert "| g | zeta | 0.3-1.05 | 0.03 | 0.23 | 0.600 |  | one window" in md.read_text()


@pytest.mark.parametrize("bad", ["", "n/a", None])
def test_a_value_that_is_not_a_number_is_undetermined(bad):
    r = row(settling_rows("g", scan([0.6, bad], [0.05, 0.05], ends=(0.2, 0.23))))
    assert math.isnan(r["settled_from"]) and r["values"] == "0.600, -"
