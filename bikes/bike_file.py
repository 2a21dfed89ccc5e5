"""Bike files for people: a complete, commented TOML file of a `Bike` (`commented_toml`, what
`shimmy bike template` writes) and its parameter table (`parameter_rows`, what `shimmy bike show`
prints). Both list every field the loader reads, in its order, with its unit, allowed range and
source; the file loads back to the same bike."""
from __future__ import annotations

import json
import math

from bikes.parameters import _OPTIONAL_SECTIONS, _RULE_TEXT, _SECTIONS, _TYRE_COEFFICIENTS, _TYRE_FIELDS, \
    Bike, RiderArms, _Field, _si_unit
from bikes.physical_ranges import BIKE_DIMENSIONS
from tyres import registry as tyre_registry

SECTION_DOCS = {
    "geometry": "Axes x forward, y right, z down; origin at the rear contact point, upright.",
    "rear_wheel": "The rear wheel (with its tyre).",
    "rear_frame": "Rear frame with the rider's body (without the handlebar-carried arm mass of [rider_arms]); "
                  "centre of mass and inertia about it.",
    "front_frame": "Front frame: fork, handlebar, stem (the steered body without the front wheel).",
    "front_wheel": "The front wheel (with its tyre).",
    "frame_twist": "The beta degree of freedom: the front assembly twists about an axis perpendicular to the steer "
                   "axis (lumped head-tube compliance, Tomiati 2018 section 2).",
    "steering": "The additional steering damper of Tomiati 2018 section 4.",
    "rider_arms": "Optional: hands-on rider; arm mass carried by the handlebar, arms as a torsional spring-damper "
                  "about the steer axis.",
    "tyres": "Both tyres alike (the paper's section 2.1).",
}
FIELD_DOCS = {
    "wheelbase": "distance between the two contact points", "trail": "mechanical trail (> 0: contact behind the "
    "steer axis)", "steer_axis_tilt": "steer axis from the vertical, top leaning back", "gravity": "acceleration of "
    "gravity", "radius": "wheel radius", "mass": "mass", "inertia_xx": "moment of inertia about x",
    "inertia_yy": "moment of inertia about y", "inertia_zz": "moment of inertia about z",
    "inertia_xz": "product of inertia xz", "com_x": "centre of mass, x", "com_z": "centre of mass, z (negative: "
    "above the road)", "axis_height": "height of the twist axis on the steer axis above the road",
    "stiffness": "twist stiffness k_beta (inf: rigid frame)", "damping": "twist damping c_beta",
    "damper": "steering damper c_delta", "grip_x": "grips, x", "grip_z": "grips, z",
    "grip_half_width": "half the distance between the grips", "steer_stiffness": "arms' stiffness about the steer axis",
    "steer_damping": "arms' damping about the steer axis", "scale": "tyre scale factor (1 = nominal)",
    "relaxation_length_alpha": "relaxation length of the side slip", "relaxation_length_gamma": "relaxation length "
    "of the camber", "C_falpha": "cornering stiffness coefficient", "C_fgamma": "camber stiffness coefficient",
    "C_malpha": "aligning torque coefficient (slip)", "C_mgamma": "twisting torque coefficient (camber)",
}


def _toml_value(x) -> str:
    if isinstance(x, str):
        return json.dumps(x)  # a TOML basic string
    if isinstance(x, float) and math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(float(x))


def _rule_text(spec: _Field) -> str:
    limit = BIKE_DIMENSIONS[spec.dimension]
    rule = _RULE_TEXT.get(spec.rule, "").replace("must be ", "").replace("must lie in ", "in ")
    within = limit.describe().split(" in ")[-1]
    return f"{rule}; within {within}" if spec.rule != "tilt" else rule


def _fields(bike: Bike):
    """(section, TOML key, value in SI, field spec, source) of every entry of the bike's file."""
    for section, (_, fields) in _SECTIONS.items():
        for f in fields:
            yield section, f.key, getattr(getattr(bike, section), f.attr), f
    if bike.rider_arms != RiderArms.none():
        for f in _OPTIONAL_SECTIONS["rider_arms"][1]:
            yield "rider_arms", f.key, getattr(bike.rider_arms, f.attr), f
    for f in _TYRE_FIELDS:
        yield "tyres", f.key, getattr(bike.tyres, f.attr), f
    for key, (name, dim) in _TYRE_COEFFICIENTS.items():
        if name in bike.tyres.coefficients:
            yield "tyres", key, bike.tyres.coefficients[name], _Field(key, name, dim, "finite")


def parameter_rows(bike: Bike) -> list[dict]:
    """One row per parameter: name (section.key, as --set takes it), value (SI), unit, source."""
    return [{"name": f"{s}.{k}", "value": v, "unit": _si_unit(spec.dimension),
             "source": bike.sources.get(f"{s}.{k}", "")} for s, k, v, spec in _fields(bike)]


def commented_toml(bike: Bike) -> str:
    """A complete bike file of `bike`, every section and entry with a comment (what it is, its unit
    and allowed range), values in SI units with their sources."""
    out = ["# shimmy bike file (load it with --bike FILE; every number: {value, unit, source}).",
           "# Units: the SI unit written beside each value; lengths may also be cm or mm, angles deg, masses g.",
           "# Change any value by its name on the command line: --set section.key=VALUE (SI units).", "",
           "[bike]", f"name = {_toml_value(bike.name)}", f"description = {_toml_value(bike.description)}"]
    section = None
    for s, key, value, spec in _fields(bike):
        if s != section:
            section = s
            out += ["", f"# {SECTION_DOCS.get(s, '')}".rstrip(), f"[{s}]"]
            if s == "tyres":
                out += [f"# tyre law: one of {', '.join(tyre_registry.models())}",
                        f"model = {_toml_value(bike.tyres.model)}"]
        unit = _si_unit(spec.dimension)
        doc = FIELD_DOCS.get(key, "tyre characteristic coefficient (Tomiati 2018, Table 2)")
        out.append(f"# {doc}, {unit}: {_rule_text(spec)}")
        source = bike.sources.get(f"{s}.{key}", "")
        entry = f"{key} = {{ value = {_toml_value(value)}, unit = {_toml_value(unit)}"
        out.append(entry + (f", source = {_toml_value(source)} }}" if source else " }"))
    return "\n".join(out) + "\n"
