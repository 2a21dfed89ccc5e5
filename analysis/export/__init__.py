"""Export of the reduced bicycle model for other tools.

* ``json``: matrices, tyre constants, normal loads and states (:mod:`.model_json`);
  :func:`rebuild` turns the file back into ``f``/``fx`` with numpy only.
* ``auto07p``: AUTO-07p C equations and constants files (:mod:`.auto07p`).

``export_model(model, "json" | "auto07p", out_dir)`` writes either and returns the paths.
"""
from __future__ import annotations

from pathlib import Path

from .auto07p import c_source, constants_cycles, constants_equilibrium, run_script, write_auto07p
from .model_json import RebuiltModel, model_to_dict, rebuild, safe_name, write_json

FORMATS = ("json", "auto07p")

__all__ = ["FORMATS", "export_model", "model_to_dict", "write_json", "rebuild", "RebuiltModel",
           "c_source", "constants_equilibrium", "constants_cycles", "run_script", "write_auto07p",
           "safe_name"]


def export_model(model, fmt: str, out_dir, name: str | None = None, speeds=(5.0, 25.0),
                 k_betas=None) -> list[Path]:
    """Write ``model`` in format ``fmt`` ('json' or 'auto07p') into ``out_dir``; returns the paths.
    ``k_betas`` (N m/rad, AUTO only): also continue the HB / LP / TR points in (v, k_beta)."""
    if fmt not in FORMATS:
        raise ValueError(f"--format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    name = name or safe_name(model.bike.name)
    out = Path(out_dir)
    if fmt == "json":
        return [write_json(model, out / f"{name}.json")]
    return write_auto07p(model, out, name, speeds=speeds, k_betas=k_betas)
