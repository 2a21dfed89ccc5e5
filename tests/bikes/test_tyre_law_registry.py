"""A tyre law written and registered here, in the test, drives both bicycle models.

The toy law: Fy/Fz = P atan(C_falpha alpha / P) + C_fgamma gamma, Mz/Fz = Q tanh(C_malpha alpha / Q)
+ C_mgamma gamma, one `ComponentTyre` class and one `register` call. Its small-angle slopes are the
four C's; the checks compare each model against the same bicycle given the LINEAR law with those
slopes (written out here), and the multibody against the reduced model."""
import numpy as np
import pytest

from bikes import load_bike
from bikes._tyre_kernel import component_table, tyre_eval
from bikes.reduced import ReducedBicycle
from tyres import ComponentTyre
from tyres import Component, LinearTyre, TyreLaw, register
from tyres.components import ATAN, TANH
from tyres.registry import SLOPES, unregister

SLOPES_TOY = dict(C_falpha_1_rad=10.0, C_fgamma_1_rad=0.9, C_malpha_m_rad=-0.25, C_mgamma_m_rad=0.03)
PEAK, TRAIL_PEAK_M = 0.5, -0.012


class ToyTyre(ComponentTyre):
    def __init__(self, C_falpha_1_rad, C_fgamma_1_rad, C_malpha_m_rad, C_mgamma_m_rad, toy_peak, toy_trail_peak_m,
                 scale=1.0, camber_torque=True):
        super().__init__(scale, camber_torque)
        self.C_falpha_1_rad, self.C_fgamma_1_rad = C_falpha_1_rad, C_fgamma_1_rad
        self.C_malpha_m_rad, self.C_mgamma_m_rad = C_malpha_m_rad, C_mgamma_m_rad
        self.toy_peak, self.toy_trail_peak_m = toy_peak, toy_trail_peak_m
        self._freeze()

    def _components(self):
        return (Component(self.C_falpha_1_rad / self.toy_peak, 1.0, self.toy_peak, ATAN),
                Component(1.0, 1.0, self.C_fgamma_1_rad),
                Component(self.C_malpha_m_rad / self.toy_trail_peak_m, 1.0, self.toy_trail_peak_m, TANH),
                Component(1.0, 1.0, self.C_mgamma_m_rad))

    def parameters(self):
        return dict(C_falpha_1_rad=self.C_falpha_1_rad, C_fgamma_1_rad=self.C_fgamma_1_rad,
                    C_malpha_m_rad=self.C_malpha_m_rad, C_mgamma_m_rad=self.C_mgamma_m_rad, toy_peak=self.toy_peak,
                    toy_trail_peak_m=self.toy_trail_peak_m, scale=self._scale, camber_torque=self._camber_torque)


@pytest.fixture(scope="module")
def toy_bike():
    register(TyreLaw("toy-atan", lambda c, scale, torque: ToyTyre(**c, scale=scale, camber_torque=torque),
                     {**SLOPES, "toy_peak": ("toy_peak", "dimensionless"),
                      "toy_trail_peak": ("toy_trail_peak_m", "length")},
                     tuple(SLOPES_TOY) + ("toy_peak", "toy_trail_peak_m")))
    overrides = {"tyres.model": "toy-atan", "tyres.coefficients.toy_peak": PEAK,
                 "tyres.coefficients.toy_trail_peak_m": TRAIL_PEAK_M}
    overrides.update({f"tyres.coefficients.{k}": v for k, v in SLOPES_TOY.items()})
    yield load_bike("racing-hands-on").with_overrides(overrides)
    unregister("toy-atan")


def toy_formula(alpha, gamma):
    """(Fy/Fz, Mz/Fz) of the toy law, written out."""
    s = SLOPES_TOY
    return (PEAK * np.arctan(s["C_falpha_1_rad"] * alpha / PEAK) + s["C_fgamma_1_rad"] * gamma,
            TRAIL_PEAK_M * np.tanh(s["C_malpha_m_rad"] * alpha / TRAIL_PEAK_M) + s["C_mgamma_m_rad"] * gamma)


def test_the_bike_file_law_is_the_toy_and_the_kernel_evaluates_it(toy_bike):
    tyre = toy_bike.tyres.make()
    assert type(tyre) is ToyTyre and tuple(tyre.slopes()) == tuple(SLOPES_TOY.values())
    table = component_table(tyre)
    for alpha, gamma in ((0.001, -0.002), (0.08, 0.05), (-0.3, 0.2)):  # linear range and deep saturation
        fy, mz, *_ = tyre_eval(alpha, gamma, table)
        assert (fy, mz) == pytest.approx(toy_formula(alpha, gamma), rel=1e-12)
        r = tyre.evaluate(alpha, gamma)
        assert (r.fy, r.mz_m) == pytest.approx(toy_formula(alpha, gamma), rel=1e-12)


def test_reduced_model_small_amplitude_follows_the_toy_slopes(toy_bike):
    toy = ReducedBicycle(toy_bike)
    linear = ReducedBicycle(toy_bike, tyre=LinearTyre(**SLOPES_TOY))
    paper = ReducedBicycle(load_bike("racing-hands-on"))
    for v in (8.0, 14.0):
        assert np.allclose(toy.straight_running_jacobian(v), linear.straight_running_jacobian(v), rtol=0, atol=1e-12)
        assert not np.allclose(toy.eigenvalues(v), paper.eigenvalues(v), rtol=1e-2)
    # the compiled right-hand side saturates like the law: a large kick integrated by the model (numba
    # kernel) and by scipy on the numpy right-hand side `f` (the law's own evaluate)
    from scipy.integrate import solve_ivp

    kick = {"steer_rate_rad_s": 6.0}
    res = toy.simulate(14.0, 0.5, initial=kick, output_step_s=0.01)
    p = toy.parameter_vector(14.0)
    ref = solve_ivp(lambda t, x: toy.f(x, p), (0.0, 0.5), res.states[:, 0], t_eval=res.t_s, rtol=1e-10, atol=1e-12)
    assert np.abs(res.slip_front_rad).max() > 0.03  # into the atan's saturation (P / C_falpha = 0.05 rad)
    scale = np.abs(ref.y).max(axis=1, keepdims=True)
    assert np.abs(res.states - ref.y).max() < 1e-6 * scale.max()
    lin = linear.simulate(14.0, 0.5, initial=kick, output_step_s=0.01)
    assert np.abs(lin.states - ref.y).max() > 1e-3 * scale.max()  # the saturation matters here


def test_multibody_small_amplitude_eigenvalues_follow_the_toy_law(toy_bike):
    """The multibody's identified weave and wobble at 14 m/s against the reduced model's eigenvalues,
    both with the toy law. Measured: rates +0.00 % (weave -0.0811 1/s) and -0.47 % (wobble -2.71 1/s),
    frequencies within 2e-5; the paper's law puts the modes at +0.050 and +0.083 1/s."""
    import exudyn  # noqa: F401  (a core dependency: missing, it fails)
    from analysis.compare import decay_time_s, identify_weave_wobble, reduced_modes
    from bikes.multibody import MultibodyBicycle

    v = 14.0
    reduced = ReducedBicycle(toy_bike)
    exact = reduced_modes(reduced, v)
    lam = sorted(identify_weave_wobble(MultibodyBicycle(toy_bike, contact="tyre"), v, decay_time_s(reduced, v)),
                 key=lambda z: z.imag)
    paper = reduced_modes(ReducedBicycle(load_bike("racing-hands-on")), v)
    for mode, z in zip(("weave", "wobble"), lam):
        e = exact[mode]
        assert abs(z.imag - e.imag) < 1e-4 * e.imag, (mode, z, e)
        assert abs(z.real - e.real) < 0.01 * abs(e.real), (mode, z, e)
        assert abs(paper[mode] - e) > 10 * abs(z - e)  # the toy's slopes moved the mode, far beyond the agreement
