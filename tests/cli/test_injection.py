"""Generated code (issue 16.6): bike names and free text reach the C source, AUTO's constants files
and script of `shimmy export --format auto07p` only as comment text with no delimiter, or reduced
to a safe identifier; hostile names change nothing outside the comments."""
import ast
import dataclasses
import json
import re

import pytest

from analysis.export.auto07p import write_auto07p
from analysis.export.model_json import c_comment_text, safe_name, write_json
from bikes import load_bike
from bikes.reduced import ReducedBicycle

HOSTILE = ["*/ int evil = 1; /*", 'say "hi" \' and \\', "line one\nline two */ evil();",
           "</script><script>evil()</script>", "$(evil) `evil` ; rm -rf /", "??/ trigraph *//* nested", "9lives", "",
           "évil ünïcode ☃ */"]
IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]{0,66}$")


@pytest.fixture(scope="module")
def base_model():
    return ReducedBicycle(load_bike("racing-hands-on"))


def _code(c_text: str) -> str:
    """The C source without its comments (block and line)."""
    return re.sub(r"//[^\n]*", "", re.sub(r"/\*.*?\*/", " ", c_text, flags=re.S))


@pytest.mark.parametrize("name", HOSTILE)
def test_a_hostile_bike_name_changes_nothing_outside_the_comments(name, base_model, tmp_path):
    hostile = dataclasses.replace(base_model.bike, name=name)
    paths = write_auto07p(_with_bike(base_model, hostile), tmp_path / "h")
    plain = write_auto07p(_with_bike(base_model, dataclasses.replace(hostile, name="plain")), tmp_path / "p")
    ident = safe_name(name)
    assert IDENT.match(ident), ident
    assert sorted(p.name for p in paths) == sorted(p.name.replace("plain", ident) for p in plain)
    c_hostile = next(p for p in paths if p.suffix == ".c").read_text()
    c_plain = next(p for p in plain if p.suffix == ".c").read_text()
    assert _code(c_hostile).replace(ident, "plain") == _code(c_plain)  # the code itself is the same
    for p in paths:
        text = p.read_text().replace(ident, "IDENT")  # the identifier may spell 'evil', as a word
        if p.name.startswith("c."):  # AUTO constants: the name only as the quoted identifier e = '...'
            assert "evil" not in text and re.search(r"^e = 'IDENT'$", text, re.M)
        if p.suffix == ".auto":  # the script is Python: it parses, and no string of it holds the hostile text
            tree = ast.parse(text)
            strings = [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)]
            assert all("evil" not in s for s in strings), strings


def _with_bike(model, bike):
    """The model with another bike name (the matrices are those of `model`)."""
    clone = ReducedBicycle.__new__(ReducedBicycle)
    clone.__dict__.update(model.__dict__)
    clone.__dict__["bike"] = bike
    return clone


@pytest.mark.parametrize("name", HOSTILE)
def test_comment_text_has_no_delimiter_and_no_line_break(name):
    text = c_comment_text(name)
    assert "*/" not in text and "/*" not in text and "\n" not in text
    assert all(32 <= ord(ch) < 127 for ch in text)


def test_the_json_export_keeps_the_name_exactly(base_model, tmp_path):
    name = HOSTILE[2]
    path = write_json(_with_bike(base_model, dataclasses.replace(base_model.bike, name=name)), tmp_path / "m.json")
    assert json.loads(path.read_text())["bike"] == name


def test_export_of_a_bike_file_with_a_hostile_name(tmp_path, cli):
    from bikes.parameters import DATA_DIR

    text = (DATA_DIR / "racing-hands-on.toml").read_text()
    path = tmp_path / "evil.toml"
    path.write_text(text.replace('name = "racing-hands-on"', 'name = "*/ int evil = 1; /* \\" \'"', 1))
    code, out, err = cli(["export", "--format", "auto07p", "--bike", path, "--out", tmp_path / "out"])
    assert code == 0, err
    c_file = next((tmp_path / "out").glob("*.c"))
    assert c_file.name == "int_evil_1.c"
    assert "evil" not in _code(c_file.read_text()).replace("int_evil_1", "IDENT")


def test_a_line_break_in_a_bike_name_is_refused(tmp_path, cli):
    from bikes.parameters import DATA_DIR

    text = (DATA_DIR / "benchmark.toml").read_text()
    path = tmp_path / "nl.toml"
    path.write_text(text.replace('name = "benchmark"', 'name = "two\\nlines"', 1))
    assert cli.error(["eig", "--rigid", "--bike", path]) == "--bike"
