"""Property-based tests (issue 16.7): the TOML loaders, the range parsers and the store reader fed
arbitrary text and values; nothing but their documented errors may come out, and whatever they
accept lies inside the documented ranges."""
import argparse
import copy
import math

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from analysis.cli.errors import UsageError
from analysis.cli.ranges import number, parse_grid, parse_interval, parse_list, parse_range
from analysis.sweep.store import _parse_lines, check_record
from bikes._io import read_toml
from bikes.parameters import _SECTIONS, DATA_DIR, BikeParameterError, bike_from_dict, load_bike
from bikes.physical_ranges import BIKE_DIMENSIONS, RANGES
from scenarios.scenario import ScenarioError, load_scenario

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
BENCHMARK = read_toml(DATA_DIR / "benchmark.toml", BikeParameterError)

values = st.recursive(
    st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(min_value=-2**63, max_value=2**63 - 1),
              st.booleans(), st.text(max_size=20)),
    lambda inner: st.one_of(st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=8), inner, max_size=3)),
    max_leaves=6)
numbers_text = st.one_of(
    st.text(alphabet="0123456789.:,-+eE infa", max_size=24),
    st.builds(lambda *xs: ":".join(str(x) for x in xs), *[st.floats(allow_nan=True, allow_infinity=True)] * 3),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=6).map(lambda xs: ",".join(map(str, xs))),
    st.text(max_size=30))


def _in_file_ranges(bike) -> bool:
    """Every numeric field of the accepted bike within its dimension's range of the table."""
    for section, (_, fields) in _SECTIONS.items():
        for f in fields:
            x = getattr(getattr(bike, section), f.attr)
            if not (BIKE_DIMENSIONS[f.dimension].contains(x) or (x == math.inf and f.rule == "positive_or_inf")):
                return False
    return True


@SETTINGS
@given(text=st.text(max_size=400))
def test_any_text_as_a_bike_file_loads_or_is_a_bike_error(text, tmp_path):
    path = tmp_path / "any.toml"
    path.write_bytes(text.encode("utf-8", "replace"))
    try:
        load_bike(path)
    except BikeParameterError as exc:
        assert "\n" not in str(exc) and str(path) in str(exc)


@SETTINGS
@given(data=st.binary(max_size=200))
def test_any_bytes_as_a_bike_file_are_a_bike_error(data, tmp_path):
    path = tmp_path / "any.toml"
    path.write_bytes(data)
    with pytest.raises(BikeParameterError):
        load_bike(path)


@SETTINGS
@given(where=st.sampled_from([(s, f.key) for s, (_, fs) in _SECTIONS.items() for f in fs]), value=values,
       as_entry_value=st.booleans())
def test_any_value_in_a_bike_file_is_accepted_in_range_or_a_bike_error(where, value, as_entry_value, tmp_path):
    data = copy.deepcopy(BENCHMARK)
    section, key = where
    if as_entry_value:
        data[section][key]["value"] = value
    else:
        data[section][key] = value
    try:
        text = tomli_w.dumps(data)
    except (TypeError, ValueError):  # not representable in TOML (e.g. a mixed array): nothing to load
        return
    path = tmp_path / "v.toml"
    path.write_text(text)
    try:
        bike = load_bike(path)
    except BikeParameterError as exc:
        assert "\n" not in str(exc) and f"{section}" in str(exc)
        return
    assert not isinstance(value, bool) and _in_file_ranges(bike)


@SETTINGS
@given(extra=st.text(min_size=1, max_size=12), where=st.sampled_from(["top", "section", "entry"]))
def test_an_unknown_name_anywhere_in_a_bike_file_is_an_error(extra, where):
    data = copy.deepcopy(BENCHMARK)
    target = {"top": data, "section": data["geometry"], "entry": data["geometry"]["trail"]}[where]
    if extra in target:
        return
    target[extra] = {"value": 1.0, "unit": "m"} if where != "entry" else "x"
    with pytest.raises(BikeParameterError, match="unknown"):
        bike_from_dict(data, "<test>")


@SETTINGS
@given(text=st.text(max_size=300))
def test_any_text_as_a_scenario_file_loads_or_is_a_scenario_error(text, tmp_path):
    path = tmp_path / "ride.toml"
    path.write_bytes(text.encode("utf-8", "replace"))
    try:
        load_scenario(path)
    except ScenarioError as exc:
        assert "\n" not in str(exc)


@SETTINGS
@given(text=numbers_text, quantity=st.sampled_from(["speed_m_s", "speed_or_rest_m_s", "k_beta_Nm_rad",
                                                    "acceleration_m_s2"]),
       cap=st.integers(min_value=1, max_value=10_000))
def test_the_range_parser_returns_values_in_range_or_a_usage_error(text, quantity, cap):
    r = RANGES[quantity]
    for parse in (lambda: parse_range(text, "--x", quantity=quantity, max_points=cap),
                  lambda: parse_range(text, "--x", default_step=0.5, quantity=quantity, max_points=cap),
                  lambda: parse_list(text, "--x", quantity=quantity, max_points=cap),
                  lambda: list(parse_interval(text, "--x", quantity=quantity))):
        try:
            got = parse()
        except UsageError as exc:
            assert exc.field == "--x" and "\n" not in str(exc)
            continue
        assert 1 <= len(got) <= cap and all(r.contains(v) for v in got), got


@SETTINGS
@given(text=numbers_text, cap=st.integers(min_value=1, max_value=10**7))
def test_a_grid_never_exceeds_its_cap(text, cap):
    try:
        grid = parse_grid(text, "--x", max_points=cap)
    except UsageError:
        return
    assert grid.count <= cap and len(grid.values()) == grid.count


@SETTINGS
@given(text=st.text(max_size=20), quantity=st.sampled_from(sorted(RANGES)))
def test_an_option_number_is_in_range_or_an_argparse_error(text, quantity):
    try:
        value = number(quantity)(text)
    except argparse.ArgumentTypeError as exc:
        assert str(exc).startswith("got ") and "; must be " in str(exc)
        return
    assert RANGES[quantity].contains(value)


@SETTINGS
@given(data=st.binary(max_size=600), lines=st.lists(values, max_size=5))
def test_the_store_reader_takes_any_bytes(data, lines):
    import json

    blob = data + b"".join((json.dumps(v, allow_nan=True) + "\n").encode() for v in lines)
    records, damaged, good_end = _parse_lines(blob)
    assert all(check_record(r) is None for r in records)
    assert 0 <= good_end <= len(blob) and all(isinstance(n, int) and why for n, why in damaged)
