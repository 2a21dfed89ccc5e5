"""The reduced 12-state model as plain JSON: matrices, tyre constants, loads, states.

The right-hand side is (``bikes.reduced``)::

    x' = (A0 + v A1 + k_beta A_kbeta + c_delta A_cdelta) x + Bf f(x)
    f  = [Fz_r fy(a_r, g_r), Fz_r mz(a_r, g_r), Fz_f fy(a_f, g_f), Fz_f mz(a_f, g_f)]
    a_r = x[8], a_f = x[9], g_r = x[10], g_f = x[11]
    fy(a, g) = F_alpha(a) + F_gamma(g),  mz(a, g) = M_alpha(a) + M_gamma(g)

and each of the four tyre components is ``y(u) = D * outer(C * inner(B * u))``
with ``inner`` in {identity, tanh, atan} and ``outer`` in {identity, sin}, where
the identity outer means ``y = D * C * inner(B * u)`` (`bikes._tyre_kernel`).
Everything needed to rebuild ``f`` and its Jacobian is in the file;
:func:`rebuild` does it with numpy only (the tests compare it with the model).
"""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
from analysis import json_data

FORMAT = "shimmy-reduced-model"
VERSION = 1
INNER = {0: "identity", 1: "tanh", 2: "atan"}
OUTER = {0: "identity", 3: "sin"}
TYRE_ROWS = ("F_alpha", "F_gamma", "M_alpha", "M_gamma")
TYRE_COLUMNS = ("B", "C", "D", "inner", "outer")
PARAMETER_NAMES = ("speed_m_s", "k_beta_Nm_rad", "c_delta_Nms_rad")

__all__ = ["model_to_dict", "write_json", "rebuild", "RebuiltModel", "safe_name", "c_comment_text"]


def safe_name(name: str) -> str:
    """A file/C-identifier friendly version of a bike name (``racing-hands-on`` -> ``racing_hands_on``):
    ASCII letters, digits and '_' only, not starting with a digit, at most 64 characters; what goes
    into file names, C identifiers and the quoted strings of AUTO's constants files."""
    s = re.sub(r"[^A-Za-z0-9_]+", "_", str(name)).strip("_")[:64].strip("_") or "bike"
    return ("b_" + s) if s[0].isdigit() else s


def c_comment_text(text: str) -> str:
    """`text` (a bike name, free text) safe inside a C block comment: one line of printable ASCII,
    with no comment delimiters (``*/`` would end the comment, ``/*`` nest one)."""
    s = "".join(ch if 32 <= ord(ch) < 127 else " " for ch in str(text))
    while "*/" in s or "/*" in s:
        s = s.replace("*/", "* /").replace("/*", "/ *")
    return " ".join(s.split())[:200]


def _state_descriptions(names) -> list[dict]:
    try:
        from bikes.result import OUTPUT_DOC
    except ImportError:  # pragma: no cover
        OUTPUT_DOC = {}
    return [{"index": i, "name": n, "description": OUTPUT_DOC.get(n, "")} for i, n in enumerate(names)]


def model_to_dict(model) -> dict:
    """Everything needed to rebuild the right-hand side of a `ReducedBicycle`, JSON-ready.

    Matrices are row-major nested lists of floats (``repr`` precision survives JSON).
    """
    s = model.matrices
    tyre = model.tyre
    table = np.asarray(model.tyre_table, float)
    params = dict(tyre.parameters()) if hasattr(tyre, "parameters") else {}
    zr, zf = (float(z) for z in s.normal_loads_N)
    bike = getattr(model, "bike", None)
    tyres = getattr(bike, "tyres", None)
    return {
        "format": FORMAT,
        "version": VERSION,
        "bike": getattr(bike, "name", ""),
        "description": getattr(bike, "description", ""),
        "equation": "x' = (A0 + v*A1 + k_beta*A_kbeta + c_delta*A_cdelta) @ x + Bf @ f(x); "
                    "f = [Fz_rear*fy(x[8], x[10]), Fz_rear*mz(x[8], x[10]), "
                    "Fz_front*fy(x[9], x[11]), Fz_front*mz(x[9], x[11])]",
        "n_states": int(model.n),
        "states": _state_descriptions(model.state_names),
        "parameters": [{"index": 0, "name": "speed_m_s", "matrix": "A1", "value": None},
                       {"index": 1, "name": "k_beta_Nm_rad", "matrix": "A_kbeta",
                        "value": float(model.k_beta_Nm_rad)},
                       {"index": 2, "name": "c_delta_Nms_rad", "matrix": "A_cdelta",
                        "value": float(model.c_delta_Nms_rad)}],
        "matrices": {"A0": s.A0.tolist(), "A1": s.A1.tolist(), "A_kbeta": s.Ak.tolist(),
                     "A_cdelta": s.Ac.tolist(), "Bf": s.Bf.tolist()},
        "normal_loads_N": {"rear": zr, "front": zf},
        "tyre_inputs": {"alpha_rear": 8, "alpha_front": 9, "gamma_rear": 10, "gamma_front": 11},
        "forces": [{"column": 0, "what": "Fz_rear * fy(alpha_rear, gamma_rear)", "unit": "N"},
                   {"column": 1, "what": "Fz_rear * mz(alpha_rear, gamma_rear)", "unit": "N m"},
                   {"column": 2, "what": "Fz_front * fy(alpha_front, gamma_front)", "unit": "N"},
                   {"column": 3, "what": "Fz_front * mz(alpha_front, gamma_front)", "unit": "N m"}],
        "tyre": {
            "class": type(tyre).__name__,
            "model": getattr(tyres, "model", ""),
            "parameters": {k: (float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v)
                           for k, v in params.items()},
            "relaxation_length_alpha_m": getattr(tyres, "relaxation_length_alpha_m", None),
            "relaxation_length_gamma_m": getattr(tyres, "relaxation_length_gamma_m", None),
            "component_table": {
                "rows": list(TYRE_ROWS),
                "columns": list(TYRE_COLUMNS),
                "values": table.tolist(),
                "inner_codes": {str(k): v for k, v in INNER.items()},
                "outer_codes": {str(k): v for k, v in OUTER.items()},
                "formula": "u = B*x; s = inner(u); y = D*sin(C*s) if outer == sin else D*C*s; "
                           "fy = F_alpha(alpha) + F_gamma(gamma); mz = M_alpha(alpha) + M_gamma(gamma); "
                           "scale and camber_torque are already folded into D",
            },
        },
    }


def write_json(model, path) -> Path:
    """Write :func:`model_to_dict` to ``path`` (a ``.json`` file)."""

    path = Path(path)
    json_data.write_json(path, model_to_dict(model), indent=1)
    return path


def _component(x, row):
    """Value and derivative of one tyre component (numpy arrays)."""
    B, C, D, inner, outer = row
    u = B * x
    inner, outer = int(inner), int(outer)
    if inner == 1:
        s = np.tanh(u)
        ds = B * (1.0 - s * s)
    elif inner == 2:
        s = np.arctan(u)
        ds = B / (1.0 + u * u)
    else:
        s = u
        ds = B * np.ones_like(u)
    if outer == 3:
        return D * np.sin(C * s), D * C * np.cos(C * s) * ds
    return D * C * s, D * C * ds


class RebuiltModel:
    """Right-hand side and Jacobian rebuilt from an exported dict (numpy only, no `bikes`)."""

    def __init__(self, data: dict):
        if data.get("format") != FORMAT:
            raise ValueError(f"not a {FORMAT} file (format = {data.get('format')!r})")
        m = data["matrices"]
        self.A0, self.A1 = np.array(m["A0"]), np.array(m["A1"])
        self.Ak, self.Ac, self.Bf = np.array(m["A_kbeta"]), np.array(m["A_cdelta"]), np.array(m["Bf"])
        self.table = np.array(data["tyre"]["component_table"]["values"])
        self.zr = data["normal_loads_N"]["rear"]
        self.zf = data["normal_loads_N"]["front"]
        self.n = int(data["n_states"])
        self.state_names = tuple(s["name"] for s in data["states"])

    def forces(self, x):
        """(f (4, ...), df/d(x8, x9, x10, x11) (4, 4, ...))."""
        t = self.table
        far, dfar = _component(x[8], t[0])
        fgr, dfgr = _component(x[10], t[1])
        mar, dmar = _component(x[8], t[2])
        mgr, dmgr = _component(x[10], t[3])
        faf, dfaf = _component(x[9], t[0])
        fgf, dfgf = _component(x[11], t[1])
        maf, dmaf = _component(x[9], t[2])
        mgf, dmgf = _component(x[11], t[3])
        zr, zf = self.zr, self.zf
        f = np.array([zr * (far + fgr), zr * (mar + mgr), zf * (faf + fgf), zf * (maf + mgf)])
        z = np.zeros_like(far)
        d = np.array([[zr * dfar, z, zr * dfgr, z], [zr * dmar, z, zr * dmgr, z],
                      [z, zf * dfaf, z, zf * dfgf], [z, zf * dmaf, z, zf * dmgf]])
        return f, d

    def matrix(self, p):
        """Linear part A0 + v A1 + k_beta Ak + c_delta Ac."""
        v, k, c = p
        return self.A0 + v * self.A1 + k * self.Ak + c * self.Ac

    def f(self, x, p):
        """x' for x (12,) or (12, K)."""
        x = np.asarray(x, float)
        return self.matrix(p) @ x + self.Bf @ self.forces(x)[0]

    def fx(self, x, p):
        """Jacobian (12, 12) for x (12,)."""
        x = np.asarray(x, float)
        J = self.matrix(p).copy()
        J[:, 8:12] += self.Bf @ self.forces(x)[1]
        return J


def rebuild(data_or_path) -> RebuiltModel:
    """A :class:`RebuiltModel` from an exported dict or JSON file path."""
    if isinstance(data_or_path, (str, Path)):
        data_or_path = json.loads(Path(data_or_path).read_text())
    return RebuiltModel(data_or_path)
