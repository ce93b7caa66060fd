"""Bad inputs by family, not by case: every analysis, plotting and table command, from a
valid invocation, with one argument replaced by a value of a family (each numeric option
by non-numbers, signs, zero, non-finite and huge values; each input file by what is not
that file: missing, a directory, a FIFO, a device, junk, another kind of file; each output
by wrong suffixes and impossible places). Whatever the case, the command ends within a
few seconds with exit 0, 1 or 2, and when it fails it says so in one line and leaves no
output behind (docs/runs.md, "Bad inputs")."""

import argparse
import os
import signal
from pathlib import Path

import pytest

from granular_rt.analysis.profiles import profiles_from_fields
from granular_rt.analysis.reduced import reduce_fields
from granular_rt.analysis.spectra import spectra_dataset
from granular_rt.cli import main
from granular_rt.cli.arguments import finite
from granular_rt.cli.parser import build_parser
from granular_rt.io import write_atomic
from granular_rt.testing import banded_fields

ROOT = Path(__file__).resolve().parents[2]
TABLE = ROOT / "docs" / "tables" / "periodic" / "exponents.csv"

#: a valid invocation of each command ({d}: the inputs, {o}: a fresh output folder)
BASE = {
    "profiles": ["profiles", "{d}/fields_0.nc", "-o", "{o}/p.nc"],
    "reduce": ["reduce", "{d}/fields_0.nc", "-o", "{o}/r.nc"],
    "spectra": ["spectra", "{d}/profiles_0.nc", "{d}/profiles_1.nc", "-o", "{o}/s.nc"],
    "scaling": ["scaling", "{d}/spectra.nc", "--table", "{o}/t.csv", "--n-boot", "2"],
    "windows": ["windows", "{d}/spectra.nc", "--table", "{o}/w.csv", "--n-boot", "2"]
    + ["--k-window", "0.3", "1.0"],
    "seeds": ["seeds", "{d}/spectra.nc", "--table", "{o}/x.csv"],
    "fingers": ["fingers", "{d}/spectra.nc", "-o", "{o}/f.nc"],
    "fronts": ["fronts", "{d}/profiles_0.nc", "-o", "{o}/fr.csv"],
    "table": ["table", str(TABLE), "-o", "{o}/t.csv"],
    "plot": ["plot", "snapshots", "{d}/fields_0.nc", "-o", "{o}/x.png", "--times", "0"],
    "info": ["info", "{d}/fields_0.nc"],
    "config": ["config", str(ROOT / "config" / "example.yaml")],
}
FLOATS = ["abc", "", "-1", "0", "nan", "inf", "-inf", "1e308", "-1e308"]
INTS = ["abc", "1.5", "-1", "0", "10000000000", "1e3"]
FILES = [
    "{d}/nothing.nc",
    "{d}",
    "{d}/fifo",
    "/dev/zero",
    "/dev/null",
    "{d}/junk.nc",
    "{d}/empty.nc",
    "{d}/table.csv",
    "{d}/fields_0.nc",
    "{d}/profiles_0.nc",
    "{d}/spectra.nc",
    "{d}/reduced.nc",
    "{d}/big.yaml",
]
OUTPUTS = ["{o}/x.txt", "{o}/x", "{o}", "{d}/fields_0.nc/x.nc", "/", "", "{o}/x.nc.part"]


def _options(command: str):
    """(option, type, nargs) of a command's parser."""
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return [
        (a.option_strings[0] if a.option_strings else a.dest, a.type, a.nargs)
        for a in sub.choices[command]._actions
        if not isinstance(a, argparse._HelpAction)
    ]


def _replace(argv, option, values):
    """argv with option's value(s) set to values (added when argv has none)."""
    out = list(argv)
    if option in out:
        i = out.index(option)
        j = i + 1
        while j < len(out) and not out[j].startswith("-"):
            j += 1
        return out[:i] + [option, *values] + out[j:]
    return out + [option, *values]


def _cases():
    cases = []
    for command, argv in BASE.items():
        positional_input = 2 if command == "plot" else 1
        for value in FILES:  # the first input file
            bad = list(argv)
            bad[positional_input] = value
            cases.append((f"{command}-input-{Path(value).name or value}", bad))
        for option, typ, nargs in _options(command):
            n = 2 if nargs == 2 else 1
            integer = getattr(typ, "__qualname__", "").startswith("count.")
            if typ in (finite, int) or integer:
                for value in INTS if integer or typ is int else FLOATS:
                    cases.append(
                        (f"{command}{option}={value}", _replace(argv, option, [value] * n))
                    )
            elif option in ("-o", "--table", "--figure", "--dependence-table"):
                for value in OUTPUTS:
                    cases.append((f"{command}{option}={value}", _replace(argv, option, [value])))
    return cases


CASES = _cases()


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("family")
    profiles = []
    for seed in (0, 1):
        fields = banded_fields([60, 57, 54, 51, 48, 45], nx=64, ny=80, seed=seed)
        fields.attrs.update(seed=seed, fluid="air", viscosity=1.8e-5)
        write_atomic(fields, d / f"fields_{seed}.nc")
        p = profiles_from_fields(fields, name=f"fields_{seed}")
        write_atomic(p, d / f"profiles_{seed}.nc")
        profiles.append(p)
    write_atomic(spectra_dataset(profiles, living=False), d / "spectra.nc")
    (d / "junk.nc").write_bytes(b"CDF\x01" + os.urandom(200))
    (d / "empty.nc").write_bytes(b"")
    (d / "table.csv").write_bytes(TABLE.read_bytes())
    write_atomic(reduce_fields(banded_fields([60, 57, 54, 51], nx=64, ny=80)), d / "reduced.nc")
    (d / "big.yaml").write_bytes(b"grains: {diameter_um: 140}\n" + b"#" * (2 << 20) + b"\n")
    os.mkfifo(d / "fifo")
    return d


def _alarm(signum, frame):  # noqa: ARG001
    raise TimeoutError("the command ran for more than 20 s")


@pytest.mark.parametrize("argv", [c[1] for c in CASES], ids=[c[0] for c in CASES])
def test_every_case_of_every_family_ends_in_one_line(inputs, tmp_path, capsys, argv):
    out = tmp_path / "out"
    out.mkdir()
    args = [a.replace("{d}", str(inputs)).replace("{o}", str(out)) for a in argv]
    before = sorted(p.name for p in inputs.iterdir())
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(20)
    try:
        code = main(args)
    except SystemExit as exc:  # (argparse: a value of the wrong type, exit 2, its own line)
        code = exc.code
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    err = capsys.readouterr().err
    assert code in (0, 1, 2), (code, err)
    assert "Traceback" not in err, err
    if code != 0:
        lines = [ln for ln in err.splitlines() if not ln.startswith("usage:")]
        assert len(lines) == 1 and lines[0].startswith("grt"), err
        assert list(out.iterdir()) == [], list(out.iterdir())  # nothing left behind
    assert sorted(p.name for p in inputs.iterdir()) == before  # the inputs untouched
