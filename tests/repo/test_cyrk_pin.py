"""The pin of CyRK (setup.cfg: cyrk>=0.20,<0.21) protects a private entry: `bikes._integrator` calls
CyRK's C solver directly, with the ODE method codes of CyRK 0.20 typed in (asking CyRK at run time
would compile numba code in every process). A CyRK whose codes or entry points differ must fail
here, not integrate silently with another method."""
import configparser
import re
from pathlib import Path

import CyRK  # a core dependency: missing, it fails instead of skipping

SETUP_CFG = Path(__file__).resolve().parents[2] / "setup.cfg"


def _pin() -> str:
    cfg = configparser.ConfigParser()
    cfg.read(SETUP_CFG)
    line = next(r for r in cfg["options"]["install_requires"].splitlines() if r.strip().lower().startswith("cyrk"))
    return re.sub(r"^\s*cyrk\s*", "", line, flags=re.I)


def test_the_installed_cyrk_is_the_pinned_one():
    from packaging.specifiers import SpecifierSet

    assert CyRK.__version__ in SpecifierSet(_pin()), (CyRK.__version__, _pin())


def test_method_codes_are_cyrks_own():
    from CyRK.cy.pyhelpers import find_ode_method_int

    from bikes._integrator import _METHODS

    assert set(_METHODS) >= {"DOP853", "LSODA", "RADAU"}
    for name, code in _METHODS.items():
        assert find_ode_method_int(name) == code, name


def test_the_private_entry_points_are_there():
    """`bikes._integrator` finds every C entry point it calls, so it does not fall back to scipy."""
    from bikes import _integrator

    assert _integrator.available()
