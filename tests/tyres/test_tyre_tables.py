"""The paper's Tables 1 and 2 as stored in tyres.registry, checked against the paper."""

import math

import pytest

from analysis.paper import paper_targets
from tyres import PAPER_TABLE1, PAPER_TABLE2, PaperTyre

# Transcribed by hand from the paper (Tables 1 and 2), independent of tyres/.
TABLE1 = {"C_fgamma_1_rad": 0.8594, "C_falpha_1_rad": 13.7510, "C_mgamma_m_rad": 0.0344, "C_malpha_m_rad": -0.3438}
TABLE2 = {"A1": 0.7000, "A2": 0.6200, "A3_m": 0.0400, "A4_m": -0.0090, "A5": 3.2300, "A6": 11.8258}



def test_tables_are_the_paper_values():
    assert PAPER_TABLE1 == TABLE1
    assert PAPER_TABLE2 == TABLE2


def test_tables_match_the_packaged_paper_file():
    ref = paper_targets()
    t1, t2 = ref["tyre_linear_table1"], ref["tyre_nonlinear_table2"]
    assert PAPER_TABLE1["C_falpha_1_rad"] == t1["C_falpha"]
    assert PAPER_TABLE1["C_fgamma_1_rad"] == t1["C_fgamma"]
    assert PAPER_TABLE1["C_malpha_m_rad"] == t1["C_malpha_m"]
    assert PAPER_TABLE1["C_mgamma_m_rad"] == t1["C_mgamma_m"]
    for key in ("A1", "A2", "A3_m", "A4_m", "A5", "A6"):
        assert PAPER_TABLE2[key] == t2[key]


def test_eq10_product_reproduces_table1_aligning_stiffness():
    # Eq. 10: C_malpha = A4*A5*A6; the paper prints 4 decimals.
    product = TABLE2["A4_m"] * TABLE2["A5"] * TABLE2["A6"]
    assert round(product, 4) == TABLE1["C_malpha_m_rad"]
    tyre = PaperTyre(13.751, 0.8594, 0.0344, **TABLE2)
    assert round(tyre.C_malpha_m_rad, 4) == -0.3438


def test_table1_is_the_per_degree_values_converted():
    # Klinger et al. 2014 give 0.24/deg, 0.015/deg, -0.006 m/deg, 0.0006 m/deg.
    per_rad = 180.0 / math.pi
    assert 0.24 * per_rad == pytest.approx(TABLE1["C_falpha_1_rad"], abs=5e-5)
    assert 0.015 * per_rad == pytest.approx(TABLE1["C_fgamma_1_rad"], abs=5e-5)
    assert -0.006 * per_rad == pytest.approx(TABLE1["C_malpha_m_rad"], abs=5e-5)
    assert 0.0006 * per_rad == pytest.approx(TABLE1["C_mgamma_m_rad"], abs=5e-5)


def test_pneumatic_trail_is_25_mm():
    # With our sign convention the trail -C_malpha/C_falpha is positive (behind the contact point).
    assert -PAPER_TABLE1["C_malpha_m_rad"] / PAPER_TABLE1["C_falpha_1_rad"] == pytest.approx(0.025, abs=5e-5)
