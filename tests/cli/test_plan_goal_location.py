"""``mirror plan --goal`` that is no formula names the option as its source, ``--goal:1:17``, as
``mirror normalize`` names ``<term>`` (was: ``1:17:`` with no source)."""
from reasoner.cli import main


def test_a_goal_parse_error_is_located_in_the_goal_option(capsys):
    assert main(["plan", "--goal", "divided(cucumber", "--objects", "knife,cucumber"]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.startswith("mirror: error: --goal:1:17: unexpected end of input (1 unclosed '(')")
    assert err.endswith("\n  divided(cucumber\n                  ^\n")
