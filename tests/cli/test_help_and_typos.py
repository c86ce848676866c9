"""The first hour's --help and typo defects (issue 23): every argument of execute, demo, schema,
plugins and repl says what it is and each of those commands has a description; a misspelt
top-level option before a command is named (it was the command's 'required' error); the dash
hint for a TERM starting with '-' is added in one place, the CLI parser's error."""
from __future__ import annotations

import pytest

from reasoner.cli import build_parser, main
from tests.cli.test_unknown_options import _refused


@pytest.mark.parametrize("command", ["execute", "demo", "schema", "plugins", "repl"])
def test_every_argument_is_described(command):
    parser = build_parser(command)._subparser(command)
    assert parser.description and len(parser.description) > 40, command
    undescribed = [a.dest for a in parser._actions if not a.help]
    assert undescribed == [], (command, undescribed)


def test_execute_help_says_what_executor_and_json_are(capsys):
    with pytest.raises(SystemExit):
        main(["execute", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "EXECUTOR the executor plugin: log, baxter" in text and "the execution report as JSON" in text


@pytest.mark.parametrize("argv,named", [(["--vrebose", "parse", "knife cut cucumber"], "'--vrebose' (did you mean --verbose?)"),
                                        (["--quiet", "--hepl"], "'--hepl' (did you mean --help?)"),
                                        (["--qiet", "schema"], "'--qiet' (did you mean --quiet?)")])
def test_a_misspelt_top_level_option_is_named(argv, named, capsys):
    err = _refused(argv, capsys)
    assert err.startswith("usage: mirror [-h]")
    assert err.rstrip().endswith(f"mirror: error: unrecognised option {named}") and "required" not in err


def test_top_level_options_and_their_abbreviations_still_work(capsys):
    assert main(["--quiet", "--verb", "schema", "Triplet"]) == 0
    assert '"title": "Triplet"' in capsys.readouterr().out


@pytest.mark.parametrize("argv", [["normalize", "-p(x)"], ["normalize", "x", "-q"], ["type"]])
def test_the_dash_hint_comes_once_from_the_parser(argv, capsys):
    err = _refused(argv, capsys)
    last = err.strip().splitlines()[-1]
    assert last.count("goes after '--'") == 1 and last.endswith(f"mirror {argv[0]} -- '-p(x)')")
    assert build_parser(argv[0])._subparser(argv[0]).dash_hint == "TERM"


def test_a_misspelt_option_of_a_dash_hinted_command_gets_the_suggestion_alone(capsys):
    err = _refused(["normalize", "--jsn", "x"], capsys)
    assert err.strip().splitlines()[-1] == "mirror normalize: error: unrecognised option '--jsn' (did you mean --json?)"
