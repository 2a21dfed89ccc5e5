"""A consistent command line (issue 17.8): every option has help, choices are real choices, the
default the help states is the one the parser uses, every output path is declared (and so checked
before the work), one ride command with --bike, and frequency-map outcomes in words."""
import argparse
import json
import re

import pytest

from analysis.cli import build_parser


def _commands(parser=None, prefix=()):
    """(command words, parser) of every command that runs (the leaves of the subcommand tree)."""
    parser = parser or build_parser()
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield prefix, parser
        return
    for name, child in subs[0].choices.items():
        yield from _commands(child, (*prefix, name))


COMMANDS = list(_commands())
OPTIONS = [pytest.param(words, a, id=f"{' '.join(words)} {a.option_strings[0] if a.option_strings else a.dest}")
           for words, p in COMMANDS for a in p._actions
           if not isinstance(a, (argparse._HelpAction, argparse._SubParsersAction))]


def test_every_command_is_reached():
    names = {" ".join(w) for w, _ in COMMANDS}
    assert {"eig", "ride", "scenario run", "bike import", "sweep monte-carlo", "report"} <= names
    assert len(names) >= 20


@pytest.mark.parametrize("words, action", OPTIONS)
def test_every_option_has_help(words, action):
    assert action.help and action.help != argparse.SUPPRESS and len(action.help) > 8, action


CHOICE_DESTS = {"model", "format", "source", "contact", "normal_load", "targets"}


@pytest.mark.parametrize("words, action", [o for o in OPTIONS if o.values[1].dest in CHOICE_DESTS])
def test_a_named_set_of_values_is_a_real_choice(words, action):
    assert action.choices, action


OUTPUT_WORDS = re.compile(r"FILE|DIR|\.png|\.toml|\.jsonl", re.I)


@pytest.mark.parametrize("words, action", [o for o in OPTIONS if o.values[1].option_strings
                                            and o.values[1].dest in ("out", "plot", "store")])
def test_every_output_path_is_declared_so_that_it_is_checked_first(words, action):
    assert getattr(action, "output_kind", None) in ("file", "folder", "store"), action


@pytest.mark.parametrize("words, parser", [pytest.param(w, p, id=" ".join(w)) for w, p in COMMANDS])
def test_the_defaults_the_help_states_are_the_defaults_used(words, parser, capsys):
    with pytest.raises(SystemExit):
        build_parser().parse_args([*words, "--help"])
    text = " ".join(capsys.readouterr().out.split())  # help lines unwrapped
    for action in parser._actions:
        if not action.option_strings or isinstance(action, argparse._HelpAction):
            continue
        flag = action.option_strings[0]
        start = text.find(flag + " ", text.find("options:"))
        assert start >= 0, flag
        nxt = re.search(r" --?[a-z]", text[start + len(flag) + 1:])
        entry = text[start: start + len(flag) + 1 + (nxt.start() if nxt else len(text))]
        stated = re.findall(r"\(default: ([^)]*?)\)", entry)
        meaningful = action.default not in (None, False, [], argparse.SUPPRESS)
        if meaningful:
            assert stated and stated[-1].replace(" ", "") == str(action.default).replace(" ", ""), \
                (flag, stated, action.default)
        else:  # no default in the parser: the help may name where it comes from, never a number of its own
            assert all(not re.match(r"[-+.\d]", s) for s in stated), (flag, stated)


def test_ride_takes_bike_and_scenario_run_is_the_same_command(cli, tmp_path):
    ride = tmp_path / "ride.toml"
    ride.write_text('[bike]\nname = "racing-hands-on"\n[speed]\nkind = "constant"\nspeed_m_s = 6.0\n'
                    '[simulation]\nduration_s = 1.0\n')
    code, out, err = cli(["ride", ride, "--bike", "benchmark", "--k-beta", "4784.2", "--json"])
    assert code == 0, err
    by_ride = json.loads(out)
    assert by_ride["bike"] == "benchmark" and by_ride["bike_overrides"] == {"k_beta_Nm_rad": 4784.2}
    own = json.loads(cli(["ride", ride, "--json"])[1])
    assert own["bike"] == "racing-hands-on" and own["peak_lateral_acceleration_g"] != \
        by_ride["peak_lateral_acceleration_g"]
    code, out, err = cli(["scenario", "run", ride, "--bike", "benchmark", "--k-beta", "4784.2", "--json"])
    assert code == 0 and json.loads(out)["peak_lateral_acceleration_g"] == by_ride["peak_lateral_acceleration_g"]


def test_frequency_map_outcomes_are_words(cli):
    from analysis.sweep.engine import SweepResult
    from analysis.sweep.points import point_list

    pts = point_list([{"speed_m_s": v} for v in (1.0, 2.0, 3.0, 4.0)], axis="speed_m_s")
    recs = [{"status": "ok"}, {"status": "failed", "error": {"type": "Fall", "message": "fell at t = 3 s"}},
            {"status": "failed", "error": {"type": "Fall", "message": "fell"}}, None]
    text = SweepResult({}, pts, ["a", "b", "c", "d"], recs).outcome_text()
    assert text == "4 points: 1 ran, 2 fell, 1 missing"
    code, out, err = cli(["sweep", "frequency-map", "--speeds", "2,14", "--k-betas", "4784.2", "--source", "both",
                          "--duration", "4", "--workers", "1", "--no-progress"])
    assert code == 0, err
    assert re.search(r"^2 points: \d+ (ran|fell)", out, re.M) and "failed" not in out.splitlines()[0], out


CHECKED_IN_THE_COMMAND = {  # plain float options whose range the command checks (each has a catalogue case)
    ("compare", "--duration"), ("hysteresis", "--hold"), ("hysteresis", "--threshold"),
    ("hysteresis", "--onset-fraction"), ("hysteresis", "--quasi-static")}


@pytest.mark.parametrize("words, action", [o for o in OPTIONS if o.values[1].type in (int, float)])
def test_every_number_option_has_a_range_from_the_table(words, action):
    """An option typed plain int/float gets no range at parse time: only the listed ones may be, and the
    catalogue checks their ranges; every other number option has a `ranges.number(quantity)` type."""
    assert (" ".join(words), action.option_strings[0]) in CHECKED_IN_THE_COMMAND


def test_the_number_types_name_a_quantity_of_the_table():
    from bikes.physical_ranges import RANGES

    typed = [a for _, p in COMMANDS for a in p._actions if hasattr(a.type, "quantity")]
    assert len(typed) >= 25 and all(a.type.quantity in RANGES for a in typed)
