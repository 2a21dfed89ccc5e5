"""The `racing-hands-on` parameter set is a physically plausible racing bicycle with a rider leaning
forward, hands on the handlebar (docs/racing-hands-on.md). Not a calibration: plausibility bounds only,
plus the numbers that must be exactly the paper's (k_beta, tyre Tables 1-2)."""
import math
from pathlib import Path

import pytest

from analysis.paper import paper_targets
from bikes import load_bike


# Bianchi Pista measured by Moore (2012), bicycleparameters app-data PistaBenchmark.txt (bicycle without
# rider). Copied here so that the other tests do not need bicycleparameters; test_pista_constants_match_file
# checks the copy against the file (bicycleparameters is a test requirement).
PISTA = {
    "IHxx": 0.0980, "IHyy": 0.0692, "IHzz": 0.0396, "IHxz": -0.0044, "mH": 2.3,
    "IFxx": 0.0553, "IFyy": 0.1062, "IRxx": 0.0552, "IRyy": 0.0764,
    "w": 0.989, "c": 0.062, "lam": 0.275762021815, "rF": 0.334, "rR": 0.332,
}


def within_50_percent(value: float, measured: float) -> bool:
    lo, hi = sorted((0.5 * measured, 1.5 * measured))
    return lo <= value <= hi


@pytest.fixture(scope="module")
def bike():
    return load_bike("racing-hands-on")


def test_total_mass(bike):
    assert 75.0 <= bike.total_mass_kg <= 95.0


def test_rear_frame_and_rider_com_height(bike):
    assert bike.rear_frame.com_z_m < 0  # above the road (z down)
    assert 0.9 <= -bike.rear_frame.com_z_m <= 1.2
    # the rider sits between the wheels, forward of the rear axle, well behind the front contact
    assert 0.25 <= bike.rear_frame.com_x_m <= 0.6 * bike.geometry.wheelbase_m


@pytest.mark.parametrize("attr,key", [
    ("inertia_xx_kg_m2", "IHxx"), ("inertia_yy_kg_m2", "IHyy"), ("inertia_zz_kg_m2", "IHzz"),
    ("inertia_xz_kg_m2", "IHxz"),
])
def test_front_frame_inertia_near_pista(bike, attr, key):
    assert within_50_percent(getattr(bike.front_frame, attr), PISTA[key]), (attr, getattr(bike.front_frame, attr))


@pytest.mark.parametrize("wheel,attr,key", [
    ("front_wheel", "inertia_xx_kg_m2", "IFxx"), ("front_wheel", "inertia_yy_kg_m2", "IFyy"),
    ("rear_wheel", "inertia_xx_kg_m2", "IRxx"), ("rear_wheel", "inertia_yy_kg_m2", "IRyy"),
])
def test_wheel_inertia_near_pista(bike, wheel, attr, key):
    value = getattr(getattr(bike, wheel), attr)
    assert within_50_percent(value, PISTA[key]), (wheel, attr, value)


def test_front_frame_mass_near_pista(bike):
    assert within_50_percent(bike.front_frame.mass_kg, PISTA["mH"])


def test_racing_geometry(bike):
    g = bike.geometry
    assert 0.95 <= g.wheelbase_m <= 1.02
    assert 0.05 <= g.trail_m <= 0.07
    assert math.radians(14.0) <= g.steer_axis_tilt_rad <= math.radians(19.0)  # head angle 71-76 deg
    for wheel in (bike.front_wheel, bike.rear_wheel):
        assert 0.32 <= wheel.radius_m <= 0.345  # 700c road tyre
        assert 0.6 <= wheel.mass_kg <= 1.6
    # beta axis at the fork crown / lower head-tube bearing
    assert 0.6 <= bike.frame_twist.axis_height_m <= 0.75


def test_static_front_load_fraction(bike):
    rear, front = bike.static_normal_loads_N()
    assert rear + front == pytest.approx(bike.total_mass_kg * bike.geometry.gravity_m_s2)
    assert 0.35 <= front / (rear + front) <= 0.50


def test_frame_twist_and_steering(bike):
    assert bike.frame_twist.stiffness_Nm_rad == 4784.2  # Tomiati 2018, section 3.1
    assert not bike.rigid
    assert 0.0 < bike.frame_twist.damping_Nms_rad <= 10.0  # small structural damping
    assert bike.steering.damper_Nms_rad == 0.0  # section 4: additional damper defaults to zero


def test_every_number_has_a_source(bike):
    keys = [f"{s}.{k}" for s, ks in {
        "geometry": ["wheelbase", "trail", "steer_axis_tilt", "gravity"],
        "rear_wheel": ["radius", "mass", "inertia_xx", "inertia_yy"],
        "front_wheel": ["radius", "mass", "inertia_xx", "inertia_yy"],
        "rear_frame": ["mass", "com_x", "com_z", "inertia_xx", "inertia_yy", "inertia_zz", "inertia_xz"],
        "front_frame": ["mass", "com_x", "com_z", "inertia_xx", "inertia_yy", "inertia_zz", "inertia_xz"],
        "frame_twist": ["axis_height", "stiffness", "damping"],
        "steering": ["damper"],
        "tyres": ["scale", "relaxation_length_alpha", "relaxation_length_gamma"],
    }.items() for k in ks]
    missing = [k for k in keys if len(bike.sources.get(k, "").strip()) < 10]
    assert not missing


@pytest.fixture(scope="module")
def targets():
    return paper_targets()


def test_k_beta_is_the_papers(bike, targets):
    assert bike.frame_twist.stiffness_Nm_rad == targets["k_beta_Nm_per_rad"]


def test_tyre_tables_are_the_papers(bike, targets):
    t1, t2 = targets["tyre_linear_table1"], targets["tyre_nonlinear_table2"]
    expected = {
        "C_falpha_1_rad": t1["C_falpha"], "C_fgamma_1_rad": t1["C_fgamma"],
        "C_malpha_m_rad": t1["C_malpha_m"], "C_mgamma_m_rad": t1["C_mgamma_m"],
        "A1": t2["A1"], "A2": t2["A2"], "A3_m": t2["A3_m"], "A4_m": t2["A4_m"], "A5": t2["A5"], "A6": t2["A6"],
    }
    assert bike.tyres.model == "paper"
    assert bike.tyres.scale == 1.0
    assert dict(bike.tyres.coefficients) == expected


def test_pista_constants_match_file():
    # bicycleparameters (with its PistaBenchmark.txt) is a test requirement (setup.cfg): a missing file fails
    import bicycleparameters as bp
    from bicycleparameters.io import load_parameter_text_file, remove_uncertainties

    path = Path(bp.__file__).parent / "app-data" / "bicycles" / "Pista" / "Parameters" / "PistaBenchmark.txt"
    assert path.is_file(), f"{path}: the reference file is missing from bicycleparameters {bp.__version__}"
    measured = remove_uncertainties(load_parameter_text_file(str(path)))
    for key, value in PISTA.items():
        assert measured[key] == pytest.approx(value, rel=1e-9), key


def test_toml_is_the_build_script_output():
    """The checked-in TOML is what tools/build_racing_bike.py generates (build-time deps only)."""
    import importlib
    import importlib.util

    for requirement in ("bicycleparameters", "yeadon"):  # test requirements (setup.cfg): no skip
        importlib.import_module(requirement)

    script = Path(__file__).resolve().parents[2] / "tools" / "build_racing_bike.py"
    spec = importlib.util.spec_from_file_location("build_racing_bike", script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.toml_text(module.build()) == module.OUT.read_text()
