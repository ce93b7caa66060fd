"""The public API of granular_rt: every name resolves, and importing the package is light."""

import subprocess
import sys

import granular_rt


def test_every_public_name_resolves():
    for name in granular_rt.__all__:
        assert getattr(granular_rt, name) is not None, name
    assert issubclass(granular_rt.ConfigError, granular_rt.InputError)
    assert issubclass(granular_rt.DEMError, granular_rt.RunError)
    assert set(dir(granular_rt)) == set(granular_rt.__all__)


def test_importing_the_package_loads_no_engine():
    code = (
        "import sys, granular_rt; "
        "print(sorted(m for m in ('numba', 'xarray', 'scipy') if m in sys.modules))"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.strip() == "[]", r.stdout + r.stderr
