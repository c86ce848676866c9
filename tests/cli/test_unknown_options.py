"""An unknown or misspelt option inside a subcommand is refused by that subcommand: its usage and
``unrecognised option '--jsn' (did you mean --json?)``, as a misspelt command name gets a
suggestion (was: the top-level usage and 'unrecognized arguments', or for a misspelt required
option only 'the following arguments are required')."""
from pathlib import Path

import pytest

from reasoner.cli import main

ROOT = Path(__file__).resolve().parents[2]
SEED = str(ROOT / "corpora" / "maniac" / "seed.ccg")


def _refused(argv, capsys) -> str:
    with pytest.raises(SystemExit) as info:
        main(argv)
    out, err = capsys.readouterr()
    assert info.value.code == 2 and out == ""
    return err


def test_unknown_option_is_named_with_the_subcommands_usage(capsys):
    err = _refused(["parse", "--lexicon", SEED, "--jsn", "knife cut cucumber"], capsys)
    assert err.startswith("usage: mirror parse ")
    assert err.rstrip().endswith("mirror parse: error: unrecognised option '--jsn' (did you mean --json?)")


def test_misspelt_required_option_is_named_not_reported_missing(capsys):
    err = _refused(["parse", "--lexicn", SEED, "knife cut cucumber"], capsys)
    assert "mirror parse: error: unrecognised option '--lexicn' (did you mean --lexicon?)" in err
    assert "required" not in err


def test_abbreviations_and_a_truly_missing_option_behave_as_before(capsys):
    assert main(["parse", "--lex", SEED, "knife cut cucumber"]) == 0
    capsys.readouterr()
    err = _refused(["parse", "knife cut cucumber"], capsys)
    assert "the following arguments are required: --lexicon/-l" in err


def test_plugin_subcommand_gets_the_same(capsys):
    from reasoner.cli import build_parser
    if build_parser("hands")._subparser("hands") is None:
        pytest.skip("the realhands plugin (mirror hands) is not installed")
    err = _refused(["hands", "--jsn", "x.jpg"], capsys)
    assert err.startswith("usage: mirror hands ")
    assert "mirror hands: error: unrecognised option '--jsn' (did you mean --json?)" in err
