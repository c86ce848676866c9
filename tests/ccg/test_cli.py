import json
import subprocess
import sys
from pathlib import Path

from reasoner.cli import main

SEED = str(Path(__file__).resolve().parents[2] / "corpora" / "maniac" / "seed.ccg")


def test_done_when(capsys):
    assert main(["parse", "--lexicon", SEED, "knife cut cucumber", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["tokens"] == ["knife", "cut", "cucumber"]
    assert out["parses"][0]["semantics"] == "cut(knife,cucumber) -> divided(cucumber)"
    assert out["parses"][0]["probability"] == 1.0


def test_human_output_and_k(capsys):
    assert main(["parse", "-l", SEED, "-k", "3", "knife cut cucumber before spoon stir bowl "
                 "then hand push box"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("1. before(") and "\n2. before(" in out and "-<" in out


def test_stdin_lines():
    proc = subprocess.run([sys.executable, "-m", "reasoner.cli", "parse", "-l", SEED, "--json",
                           "--no-derivation"], input="knife cut cucumber\n\nspoon stir bowl\n",
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    lines = [json.loads(line) for line in proc.stdout.splitlines()]
    assert [line["parses"][0]["semantics"] for line in lines] == [
        "cut(knife,cucumber) -> divided(cucumber)", "stir(spoon,bowl)"]


def test_bad_input_exits_2(capsys, tmp_path):
    bad = tmp_path / "bad.ccg"
    bad.write_text("cut := (AP\\NP/NP : x\n")
    assert main(["parse", "-l", str(bad), "cut"]) == 2
    err = capsys.readouterr()
    assert err.out == "" and f"{bad}:1:" in err.err
    assert main(["parse", "-l", SEED, "knife cut cucumber", "-k", "0"]) == 2


def test_no_parse_exits_1(capsys):
    assert main(["parse", "-l", SEED, "knife knife"]) == 1
    assert "no parse" in capsys.readouterr().out


def test_evaluate_with_bad_arguments_says_one_line(capsys, tmp_path):
    """mirror evaluate's own arguments: a missing or unknown one is one error line naming it
    and the usage (was: argparse's usage, its error, then a second error line)."""
    test = tmp_path / "t.jsonl"
    test.write_text('{"tokens": ["knife", "cut", "cucumber"], '
                    '"semantics": "cut(knife,cucumber) -> divided(cucumber)"}\n')
    for argv, what in ((["evaluate", SEED], "the following arguments are required: test"),
                       (["evaluate", SEED, str(test), "--bogus"], "unrecognized arguments: --bogus")):
        assert main(argv) == 2
        out, err = capsys.readouterr()
        assert out == "" and len(err.strip().splitlines()) == 1, err
        assert what in err and "usage: mirror evaluate LEXICON TEST.jsonl" in err
    assert main(["evaluate", SEED, str(test)]) == 0
    assert "exact match (α-equivalence): 1/1" in capsys.readouterr().out


def test_evaluate_a_parse_without_meaning_is_an_error_of_its_example(capsys, tmp_path):
    """A lexicon keeping a template-less generator (a learning seed's 'an unknown word may be
    an action') parses an unseen verb to no meaning: that example fails with the reason, the
    others are still scored (was: AttributeError from the α-equivalence of None)."""
    lex = tmp_path / "L.ccg"
    lex.write_text("type N : e\ntype NP : e\ntype AP : t\nstart AP\nunary N => NP\n"
                   "knife := N : knife\ncucumber := N : cucumber\n"
                   "cut := (AP\\NP)/NP : \\y.\\x.cut(x,y) -> divided(y)\n"
                   "generator /[a-z]+/ := (AP\\NP)/NP\n")
    test = tmp_path / "t.jsonl"
    test.write_text('{"id": "a", "tokens": ["knife", "cut", "cucumber"], '
                    '"semantics": "cut(knife,cucumber) -> divided(cucumber)"}\n'
                    '{"id": "b", "tokens": ["knife", "dice", "cucumber"], '
                    '"semantics": "dice(knife,cucumber) -> divided(cucumber)"}\n')
    assert main(["evaluate", str(lex), str(test)]) == 1
    out = capsys.readouterr().out
    assert "coverage: 1/2" in out and "exact match (α-equivalence): 1/2" in out
    assert "b knife dice cucumber: expected" in out and "the best parse has no meaning (no semantics for 'dice')" in out
