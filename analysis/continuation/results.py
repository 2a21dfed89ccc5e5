"""Result objects (dataclasses with arrays) returned by the continuation engine."""
from __future__ import annotations

from analysis.json_data import dumps, to_json_data
from dataclasses import dataclass, field, fields
from typing import Any, List, Optional

import numpy as np

from .collocation import CollocationScheme, evaluate_profile, profile_extrema

__all__ = ["STOP_BOUNDS", "STOP_EQUILIBRIUM", "STOP_CODIM2", "STOP_REASONS", "Equilibrium", "EigenvalueScan",
           "HopfPoint", "HopfCurve", "Cycle", "SpecialPoint", "Branch", "BifurcationCurve", "MonodromyResult",
           "to_jsonable"]


# Why a branch or curve ended (``stop_reason``): the engine's whole vocabulary.
STOP_BOUNDS = "parameters left bounds"
STOP_EQUILIBRIUM = "branch returned to an equilibrium (Hopf point)"
STOP_CODIM2 = "codim-2 point reached"
STOP_REASONS = ("parameter left bounds", STOP_BOUNDS, STOP_EQUILIBRIUM, STOP_CODIM2,
                "period above period_max", "amplitude below amplitude_min", "step size below h_min",
                "max_steps reached")


def to_jsonable(value: Any) -> Any:
    """Plain JSON data of results: `analysis.json_data.to_json_data` (the one encoding: complex as
    {re, im}, non-finite as null), anything it does not know as its text."""
    return to_json_data(value, default=str)


def _save_npz(path, arrays: dict, meta: dict) -> None:
    """Write arrays plus a JSON metadata string to ``path`` (.npz)."""
    from bikes.atomic_files import write_npz

    arrays = {k: np.asarray(v) for k, v in arrays.items() if v is not None}
    write_npz(path, compressed=True, meta_json=np.array(dumps(meta, default=str)), **arrays)


@dataclass
class Equilibrium:
    """An equilibrium ``f(x, p) = 0`` with the eigenvalues of ``fx``."""

    x: np.ndarray
    parameters: np.ndarray
    eigenvalues: np.ndarray
    converged: bool
    iterations: int
    residual: float

    def to_dict(self) -> dict:
        """JSON-friendly dict."""
        return to_jsonable({f.name: getattr(self, f.name) for f in fields(self)})


@dataclass
class EigenvalueScan:
    """Eigenvalues of the Jacobian along a parameter (``eigenvalues_along``).

    ``eigenvalues[k]`` are sorted by decreasing real part at ``values[k]``.
    """

    index: int
    values: np.ndarray
    equilibria: np.ndarray
    eigenvalues: np.ndarray
    parameters: np.ndarray

    @property
    def max_real(self) -> np.ndarray:
        """Largest real part (spectral abscissa) at each value."""
        return self.eigenvalues.real.max(axis=1)

    def hopf_brackets(self, min_imag: float = 1e-8) -> List[tuple]:
        """Consecutive value pairs where the number of complex eigenvalues
        with positive real part changes (a pair crossed the imaginary axis)."""
        ev = self.eigenvalues
        cnt = np.sum((ev.real > 0) & (np.abs(ev.imag) > min_imag), axis=1)
        idx = np.nonzero(np.diff(cnt))[0]
        return [(float(self.values[k]), float(self.values[k + 1])) for k in idx]

    def to_dict(self) -> dict:
        """JSON-friendly dict."""
        return to_jsonable({f.name: getattr(self, f.name) for f in fields(self)})


@dataclass
class HopfPoint:
    """A refined Hopf point of an equilibrium.

    ``eigenvector`` q satisfies ``fx q = i omega q``, ``q^H q = 1``;
    ``left_eigenvector`` p satisfies ``fx^T p = -i omega p``, ``p^H q = 1``.
    ``lyapunov`` is the first Lyapunov coefficient l1 (Kuznetsov's
    normalisation); ``criticality`` is 'supercritical' for l1 < 0.
    """

    index: int
    parameter: float
    parameters: np.ndarray
    x: np.ndarray
    omega: float
    eigenvector: np.ndarray
    left_eigenvector: np.ndarray
    eigenvalues: np.ndarray
    lyapunov: float
    criticality: str
    residual: float
    converged: bool

    @property
    def period(self) -> float:
        """Period 2 pi / omega of the emerging cycle."""
        return 2.0 * np.pi / self.omega

    def to_dict(self) -> dict:
        """JSON-friendly dict."""
        return to_jsonable({f.name: getattr(self, f.name) for f in fields(self)})


@dataclass
class SpecialPoint:
    """A detected (and normally located) special point on a branch or curve.

    ``type``: 'LPC', 'NS', 'PD', 'BPC' on cycle branches ('H' where a cycle
    branch runs back into a Hopf point); 'HH', 'ZH', 'GH' on Hopf curves.
    ``parameter`` is the value of the continuation parameter, ``parameters``
    the full parameter vector.  ``multipliers`` are Floquet multipliers
    (cycles; index 0 trivial) or eigenvalues (Hopf-curve points).
    ``branch_index`` is the index of the last regular branch point before
    it.  ``cycle`` holds the located orbit, ``tangent`` the branch tangent
    (used to restart or to trace the point in two parameters).
    """

    type: str
    parameter: float
    parameters: np.ndarray
    period: float
    multipliers: np.ndarray
    state: np.ndarray
    branch_index: int
    cycle: Optional["Cycle"] = None
    located: bool = True
    test_value: float = 0.0
    info: dict = field(default_factory=dict)
    tangent: Optional[np.ndarray] = field(default=None, repr=False)

    def to_dict(self) -> dict:
        """JSON-friendly dict (the tangent is left out)."""
        d = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "tangent"}
        return to_jsonable(d)


@dataclass
class Cycle:
    """A periodic orbit in collocation form.

    ``profile[g]`` is the state at mesh node ``g`` (``ntst*ncol + 1`` nodes,
    the last equal to the first); ``mesh`` holds the ``ntst + 1`` interval
    ends in scaled time [0, 1]; physical time is ``t * period``.
    """

    mesh: np.ndarray
    profile: np.ndarray
    period: float
    parameters: np.ndarray
    index: int
    ncol: int

    @property
    def ntst(self) -> int:
        """Number of mesh intervals."""
        return len(self.mesh) - 1

    @property
    def parameter(self) -> float:
        """Value of the continuation parameter."""
        return float(self.parameters[self.index])

    @property
    def scheme(self) -> CollocationScheme:
        """Collocation basis of this orbit's degree."""
        return CollocationScheme.make(self.ncol)

    def evaluate(self, t) -> np.ndarray:
        """States ``(n, len(t))`` at scaled times ``t`` (taken modulo 1)."""
        t = np.mod(np.atleast_1d(np.asarray(t, dtype=float)), 1.0)
        return evaluate_profile(self.scheme, self.mesh, self.profile, t)

    def sample(self, npoints: int = 200):
        """``(times, states)``: physical times over one period and states ``(n, npoints)``."""
        t = np.linspace(0.0, 1.0, npoints)
        return t * self.period, self.evaluate(t)

    def extrema(self):
        """``(x_min, x_max)`` per component from the interpolating polynomials."""
        return profile_extrema(self.scheme, self.mesh, self.profile)

    @property
    def amplitude(self) -> np.ndarray:
        """max_t |x_i(t)| for each component."""
        lo, hi = self.extrema()
        return np.maximum(np.abs(lo), np.abs(hi))

    @property
    def initial_state(self) -> np.ndarray:
        """State at t = 0."""
        return self.profile[0].copy()

    def to_dict(self) -> dict:
        """JSON-friendly dict."""
        return to_jsonable({f.name: getattr(self, f.name) for f in fields(self)})


@dataclass
class HopfCurve:
    """A curve of Hopf points in the plane of parameters ``indices``."""

    indices: tuple
    parameters: np.ndarray      # (K, P)
    x: np.ndarray               # (K, n)
    omega: np.ndarray           # (K,)
    eigenvalues: np.ndarray     # (K, n) sorted by decreasing real part
    lyapunov: np.ndarray        # (K,)
    special_points: List[SpecialPoint]
    stop_reason: str = ""
    ends: list = field(default_factory=list)   # per direction: 'EP' / 'BT' SpecialPoint or None

    @property
    def p1(self) -> np.ndarray:
        """Values of the first parameter along the curve."""
        return self.parameters[:, self.indices[0]]

    @property
    def p2(self) -> np.ndarray:
        """Values of the second parameter along the curve."""
        return self.parameters[:, self.indices[1]]

    def __len__(self) -> int:
        """Number of curve points."""
        return len(self.omega)

    def to_dict(self) -> dict:
        """JSON-friendly dict."""
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        return to_jsonable(d)

    def save_npz(self, path) -> None:
        """Save arrays and special points (JSON) to ``path``."""
        _save_npz(path, {"parameters": self.parameters, "x": self.x, "omega": self.omega,
                         "eigenvalues": self.eigenvalues, "lyapunov": self.lyapunov},
                  {"indices": self.indices, "stop_reason": self.stop_reason,
                   "special_points": self.special_points, "ends": self.ends})


@dataclass
class Branch:
    """A branch of periodic orbits continued in parameter ``index``.

    ``multipliers[k, 0]`` is the trivial Floquet multiplier (ideally 1), the
    other columns the nontrivial ones sorted by decreasing modulus;
    ``stable[k]`` means all nontrivial multipliers lie inside the unit circle.
    ``amplitude[k, i]`` is max_t |x_i(t)|.
    """

    index: int
    parameters0: np.ndarray
    parameter: np.ndarray       # (K,)
    period: np.ndarray          # (K,)
    amplitude: np.ndarray       # (K, n)
    x_min: np.ndarray           # (K, n)
    x_max: np.ndarray           # (K, n)
    multipliers: np.ndarray     # (K, n) complex
    stable: np.ndarray          # (K,) bool
    arclength: np.ndarray       # (K,)
    mesh: np.ndarray            # (K, ntst+1)
    profiles: np.ndarray        # (K, ntst*ncol+1, n)
    ncol: int
    special_points: List[SpecialPoint]
    stop_reason: str = ""
    start: Any = None
    newton_iterations: np.ndarray = None

    def __len__(self) -> int:
        """Number of orbits."""
        return len(self.parameter)

    def cycle(self, k: int) -> Cycle:
        """The orbit at branch point ``k``."""
        p = self.parameters0.copy()
        p[self.index] = self.parameter[k]
        return Cycle(self.mesh[k].copy(), self.profiles[k].copy(), float(self.period[k]),
                     p, self.index, self.ncol)

    @property
    def trivial_multiplier_error(self) -> np.ndarray:
        """|mu_trivial - 1| per orbit: a cheap discretisation-accuracy indicator
        (raise ``ntst`` / use ``adapt_mesh`` when it exceeds ~1e-4)."""
        return np.abs(self.multipliers[:, 0] - 1.0)

    def special(self, kind: str) -> List[SpecialPoint]:
        """Special points of one type ('LPC', 'NS', 'PD', 'BPC')."""
        return [sp for sp in self.special_points if sp.type == kind]

    def to_dict(self, include_profiles: bool = False) -> dict:
        """JSON-friendly dict; orbit profiles only on request (they are large)."""
        skip = set() if include_profiles else {"profiles", "mesh"}
        d = {f.name: getattr(self, f.name) for f in fields(self) if f.name not in skip}
        return to_jsonable(d)

    def save_npz(self, path) -> None:
        """Save all arrays (profiles included) and special points (JSON) to ``path``."""
        arrays = {f.name: getattr(self, f.name) for f in fields(self)
                  if isinstance(getattr(self, f.name), np.ndarray)}
        _save_npz(path, arrays, {"index": self.index, "ncol": self.ncol,
                                 "stop_reason": self.stop_reason,
                                 "special_points": self.special_points})


@dataclass
class BifurcationCurve:
    """A curve of cycle bifurcations (LPC or NS) in two parameters.

    ``parameter`` holds the values of the continuation parameter ``index`` and
    ``second`` those of parameter ``second_index`` along the curve; ``points``
    one SpecialPoint (orbit and tangent) per curve point; ``special_points`` the
    codim-2 points found on it; ``ends`` one SpecialPoint per end ('EP' at the
    edge of the box, 'HH' / 'GH' where the orbit shrinks to the equilibrium,
    'R1' / 'R2' at a strong resonance, None where the continuation gave up);
    ``angle`` the NS angle theta (rad) of the multipliers ``e^{+-i theta}``;
    ``normal_form`` the fold coefficient ``b_w`` (LPC, critical eigenfunction of unit
    L2 norm, see :func:`.cycle_normal_forms.fold_coefficient`) or ``Re d`` (NS);
    ``unit_circle_error`` the distance of the critical multiplier(s) to their
    defining value (1 for LPC, the unit circle for NS) from the monodromy matrix;
    ``coefficients`` per point: ``b``, ``b_w``, ``kappa`` (LPC) or ``d`` (NS).
    """

    type: str
    index: int
    second_index: int
    parameter: np.ndarray
    second: np.ndarray
    period: np.ndarray
    multipliers: np.ndarray
    amplitude: np.ndarray
    points: List[SpecialPoint]
    stop_reason: str = ""
    special_points: List[SpecialPoint] = field(default_factory=list)
    ends: list = field(default_factory=list)
    angle: Optional[np.ndarray] = None
    normal_form: Optional[np.ndarray] = None
    unit_circle_error: Optional[np.ndarray] = None
    coefficients: list = field(default_factory=list)

    def __len__(self) -> int:
        """Number of curve points."""
        return len(self.parameter)

    def to_dict(self) -> dict:
        """JSON-friendly dict (the orbits of the curve points left out)."""
        d = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "points"}
        return to_jsonable(d)

    def save_npz(self, path) -> None:
        """Save the curve arrays to ``path``."""
        _save_npz(path, {"parameter": self.parameter, "second": self.second,
                         "period": self.period, "multipliers": self.multipliers,
                         "amplitude": self.amplitude, "angle": self.angle,
                         "normal_form": self.normal_form,
                         "unit_circle_error": self.unit_circle_error},
                  {"type": self.type, "index": self.index, "second_index": self.second_index,
                   "stop_reason": self.stop_reason, "special_points": self.special_points,
                   "ends": self.ends})


@dataclass
class MonodromyResult:
    """Monodromy matrix of a periodic orbit and its eigenvalues."""

    matrix: np.ndarray
    multipliers: np.ndarray
    x_end: np.ndarray
    method: str

    def to_dict(self) -> dict:
        """JSON-friendly dict."""
        return to_jsonable({f.name: getattr(self, f.name) for f in fields(self)})
