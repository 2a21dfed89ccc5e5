"""A `Bike` from a parameter set of the `bicycleparameters` package (Moore 2012; optional extra
``bicycleparameters``): the Meijaard et al. (2007) benchmark parameters of its measured bicycles
(Benchmark, Browser, Browserins, Crescendo, Fisher, Pista, Rigid, Silver, Yellow, Yellowrev) or of
any data folder in its layout (``<folder>/bicycles/<Name>/Parameters/<Name>Benchmark.txt``).

The benchmark set is a rigid (Whipple) bicycle: the frame twist is rigid (k_beta = inf), there is no
steering damper and no rider arms; the tyres, which the benchmark does not have, are copied from a
shipped bike (`TYRES_FROM`, the paper's tyres) with that source written beside them.

Three of the measured sets give a frame yy inertia that breaks the triangle inequality of a real
body (Browser: rear frame IByy; Yellow, Yellowrev: front frame IHyy), a measurement error in a
value the rigid model never reads (the lateral dynamics use xx, zz and xz only). They are imported
with `UnphysicalValueWarning` naming the value, which is nudged to the nearest admissible one, and
its source says so.
"""
from __future__ import annotations

import contextlib
import io
import math
import os
import warnings
from pathlib import Path

TYRES_FROM = "benchmark"
# benchmark symbol -> (section, TOML key); units are SI (lam in rad)
FIELDS = {
    "w": ("geometry", "wheelbase"), "c": ("geometry", "trail"), "lam": ("geometry", "steer_axis_tilt"),
    "g": ("geometry", "gravity"),
    "rR": ("rear_wheel", "radius"), "mR": ("rear_wheel", "mass"), "IRxx": ("rear_wheel", "inertia_xx"),
    "IRyy": ("rear_wheel", "inertia_yy"),
    "mB": ("rear_frame", "mass"), "xB": ("rear_frame", "com_x"), "zB": ("rear_frame", "com_z"),
    "IBxx": ("rear_frame", "inertia_xx"), "IByy": ("rear_frame", "inertia_yy"), "IBzz": ("rear_frame", "inertia_zz"),
    "IBxz": ("rear_frame", "inertia_xz"),
    "mH": ("front_frame", "mass"), "xH": ("front_frame", "com_x"), "zH": ("front_frame", "com_z"),
    "IHxx": ("front_frame", "inertia_xx"), "IHyy": ("front_frame", "inertia_yy"),
    "IHzz": ("front_frame", "inertia_zz"), "IHxz": ("front_frame", "inertia_xz"),
    "rF": ("front_wheel", "radius"), "mF": ("front_wheel", "mass"), "IFxx": ("front_wheel", "inertia_xx"),
    "IFyy": ("front_wheel", "inertia_yy"),
}
_UNITS = {"wheelbase": "m", "trail": "m", "steer_axis_tilt": "rad", "gravity": "m/s^2", "radius": "m", "mass": "kg",
          "com_x": "m", "com_z": "m"}


class UnphysicalValueWarning(UserWarning):
    """A published value breaks a rule of real bodies and was nudged to import the set."""


class ImportFailed(ValueError):
    """The parameter set cannot be found or read (the message names it)."""


def shipped_data_folder() -> Path:
    """The data folder that ships with bicycleparameters (its measured bicycles)."""
    try:
        import bicycleparameters
    except ImportError:
        raise ImportFailed("bicycleparameters is not installed; pip install bicycleparameters (the optional "
                           "extra 'bicycleparameters')") from None
    return Path(bicycleparameters.__file__).parent / "app-data"


def available(data_folder: str | Path | None = None) -> list[str]:
    """Names of the parameter sets in `data_folder` (default: those bicycleparameters ships)."""
    folder = Path(data_folder) if data_folder else shipped_data_folder()
    return sorted(p.parent.parent.name for p in folder.glob("bicycles/*/Parameters/*Benchmark.txt"))


def benchmark_parameters(name: str, data_folder: str | Path | None = None) -> dict[str, float]:
    """The nominal benchmark parameters of `name`, as bicycleparameters reads them (SI, lam in rad)."""
    from bikes.physical_ranges import suggest

    folder = Path(data_folder) if data_folder else shipped_data_folder()
    names = available(folder)
    if name not in names:
        raise ImportFailed(f"no parameter set {name!r} in {folder}; {suggest(name, names)}")
    import bicycleparameters as bp

    with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        bicycle = bp.Bicycle(name, pathToData=os.fspath(folder))
    par = bicycle.parameters["Benchmark"]
    return {k: float(getattr(par[k], "nominal_value", par[k])) for k in FIELDS}


def _nudged_yy(ixx: float, iyy: float, izz: float, ixz: float) -> float | None:
    """The admissible yy inertia nearest `iyy` (triangle inequality of the principal moments with
    the two of the xz plane), or None if `iyy` is admissible."""
    mean, half = (ixx + izz) / 2, math.hypot((ixx - izz) / 2, ixz)
    p1, p2 = mean - half, mean + half
    low, high = p2 - p1, p1 + p2
    if low <= iyy <= high:
        return None
    return high * (1 - 1e-9) if iyy > high else low * (1 + 1e-9)


def bike_from_benchmark(name: str, par: dict[str, float], source: str):
    """The Bike of benchmark parameters `par` (see the module doc), checked by the bike loader."""
    from bikes.parameters import bike_from_dict, load_bike

    data: dict = {"bike": {"name": name, "description": f"{name}: benchmark parameters from {source}; rigid "
                                                        f"frame, tyres of the shipped {TYRES_FROM!r} bike"}}
    for symbol, (section, key) in FIELDS.items():
        unit = _UNITS.get(key, "kg m^2")
        data.setdefault(section, {})[key] = {"value": par[symbol], "unit": unit, "source": f"{source} ({symbol})"}
    for section, body in (("rear_frame", "B"), ("front_frame", "H")):
        nudged = _nudged_yy(par[f"I{body}xx"], par[f"I{body}yy"], par[f"I{body}zz"], par[f"I{body}xz"])
        if nudged is not None:
            warnings.warn(f"{name}: {section}.inertia_yy = {par[f'I{body}yy']:g} kg m^2 (I{body}yy) breaks the "
                          f"triangle inequality of a real body; imported as {nudged:.6g} kg m^2 (the rigid model "
                          "does not read it)", UnphysicalValueWarning, stacklevel=2)
            entry = data[section]["inertia_yy"]
            entry["value"] = nudged
            entry["source"] += f"; published {par[f'I{body}yy']:g} breaks the triangle inequality, nudged"
    template = load_bike(TYRES_FROM).to_toml_dict()
    head = max(0.05, min(-par["zH"], 2.9 * min(par["rR"], par["rF"])))
    data["frame_twist"] = {
        "axis_height": {"value": head, "unit": "m", "source": "not in the benchmark (rigid frame): front frame "
                                                              "centre-of-mass height, a placeholder"},
        "stiffness": {"value": math.inf, "unit": "N m/rad", "source": "benchmark: rigid frame"},
        "damping": {"value": 0.0, "unit": "N m s/rad", "source": "benchmark: rigid frame"}}
    data["steering"] = {"damper": {"value": 0.0, "unit": "N m s/rad", "source": "benchmark: no steering damper"}}
    data["tyres"] = {k: ({**v, "source": f"not in the benchmark: from the shipped {TYRES_FROM!r} bike: "
                                         f"{v.get('source', '')}"} if isinstance(v, dict) else v)
                     for k, v in template["tyres"].items()}
    return bike_from_dict(data, where=f"{source}")


def import_bike(name: str, data_folder: str | Path | None = None):
    """The Bike of bicycleparameters' parameter set `name` (warnings: `UnphysicalValueWarning`)."""
    import bicycleparameters

    par = benchmark_parameters(name, data_folder)
    version = getattr(bicycleparameters, "__version__", "")
    where = f"bicycleparameters {version} {name}Benchmark.txt".replace("  ", " ")
    return bike_from_benchmark(name.lower(), par, where)
