"""``mirror trees`` and ``mirror commands`` on the shipped files of corpora/sequences/."""
import json
from pathlib import Path

import pytest

from reasoner.cli import main

SEQUENCES = Path(__file__).resolve().parents[2] / "corpora" / "sequences"
EGG = str(SEQUENCES / "eggplant.txt")


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_trees_penn_one_line_per_observation(capsys):
    code, out, err = run(capsys, "trees", EGG, "--format", "penn")
    lines = out.splitlines()
    assert code == 0 and len(lines) == 6 and err == ""
    assert lines[0] == "(HP (H LeftHand) (AP (A Grasp1) (O Knife)))"
    assert lines[5] == "(H LeftHand) (O Knife) (H RightHand) (O Eggplant)"
    assert "DUMMY" not in out and ".1" not in out
    code, out, _ = run(capsys, "trees", EGG, "--ids")
    assert out.splitlines()[0] == "(HP.5 (H.1 LeftHand) (AP.4 (A.3 Grasp1) (O.2 Knife)))"


@pytest.mark.parametrize("name", ["sandwich", "bread", "saw_plank", "assemble_plank"])
def test_trees_on_every_lab_sequence(capsys, name):
    code, out, _ = run(capsys, "trees", str(SEQUENCES / f"{name}.txt"))
    n = sum(1 for line in (SEQUENCES / f"{name}.txt").read_text().splitlines() if line.strip() and not line.startswith("#"))
    assert code == 0 and len(out.splitlines()) == n


def test_trees_jsonl_input_and_json_text_dot_output(tmp_path, capsys):
    path = tmp_path / "s.jsonl"
    path.write_text('{"subject": "LeftHand", "action": "Grasp", "patient": "Knife"}\n'
                    '{"subject": "LeftHand", "action": "Ungrasp", "patient": "Knife"}\n')
    code, out, _ = run(capsys, "trees", str(path), "--format", "json")
    records = [json.loads(line) for line in out.splitlines()]
    assert code == 0 and records[0]["penn"] == "(HP (H LeftHand) (AP (A Grasp1) (O Knife)))"
    assert records[1]["forest"] == [{"label": "H", "children": ["LeftHand"]}, {"label": "O", "children": ["Knife"]}]
    code, out, _ = run(capsys, "trees", str(path), "--format", "text")
    assert out.startswith("# 0: LeftHand Grasp Knife\nDUMMY\n└── HP")
    code, out, _ = run(capsys, "trees", str(path), "--format", "dot")
    assert out.count("digraph forest_") == 2


def test_trees_errors_exit_2_with_nothing_on_stdout(tmp_path, capsys):
    path = tmp_path / "bad.txt"
    path.write_text("LeftHand Grasp Knife\nKnife FinishedCut Eggplant\n")
    code, out, err = run(capsys, "trees", str(path))
    assert code == 2 and out == ""
    assert "observation 1 (Knife FinishedCut Eggplant)" in err and len(err.strip().splitlines()) == 1
    code, out, err = run(capsys, "trees", str(path), "--lenient")
    assert code == 1 and len(out.splitlines()) == 2 and "lenient" in err
    code, out, err = run(capsys, "trees", str(tmp_path / "missing.txt"))
    assert code == 2 and "no such file" in err


def test_trees_commands_and_treebank(tmp_path, capsys):
    code, out, _ = run(capsys, "trees", EGG, "--commands", "--default-grasp", "PoS")
    assert out.splitlines() == ["Grasp_PoS(LeftHand, Knife)", "Grasp_PoS(RightHand, Eggplant)",
                                "Cut(Knife, Eggplant)", "Ungrasp(RightHand, Eggplant)", "Ungrasp(LeftHand, Knife)"]
    bank = tmp_path / "egg.treebank"
    code, _, _ = run(capsys, "trees", EGG, "--treebank", str(bank))
    code, out, _ = run(capsys, "treebank", "--check", str(bank))
    assert code == 0 and "0 differing" in out


def test_shipped_treebank_checks(capsys):
    code, out, _ = run(capsys, "treebank", "--check", str(SEQUENCES / "lab.treebank"))
    assert code == 0 and out.strip() == "5 episodes, 38 observations, 0 differing"


def test_commands_json_on_shipped_sentences(capsys):
    code, out, _ = run(capsys, "commands", str(SEQUENCES / "visual_sentences.jsonl"), "--json")
    records = [json.loads(line) for line in out.splitlines()]
    assert code == 0 and len(records) == 22
    assert set(records[0]) == {"tree", "probability", "commands"}
    assert records[0]["commands"] == ["Grasp_PoS(LeftHand, Knife)", "Grasp_PrS(RightHand, Tofu)", "Cut(Knife, Tofu)"]
    assert records[0]["tree"].startswith("(HP (HP (H LeftHand) (AP (G1 PoS) (O1 Knife)))")
    assert records[1]["commands"][0] == "Grasp_PrS(LeftHand, spoon)"  # data-model name precision_small
    assert all(0 < r["probability"] < 1 for r in records)


def test_commands_text_and_kbest(capsys):
    code, out, _ = run(capsys, "commands", str(SEQUENCES / "visual_sentences.jsonl"), "--k", "2")
    assert code == 0 and out.startswith("# sentence 1 (cut_tofu)\n1. tree: (HP")
    assert "2. tree:" in out and "   commands: Grasp_PoS(LeftHand, Knife); Grasp_PrS(RightHand, Tofu); Cut(Knife, Tofu)" in out


def test_commands_bad_input_exit_2(tmp_path, capsys):
    path = tmp_path / "vs.jsonl"
    path.write_text('{"left_grasp": {"Claw": 1}, "left_object": {"k": 1}, "action": {"Cut": 1}, '
                    '"right_grasp": {"PoS": 1}, "right_object": {"t": 1}}\n')
    code, out, err = run(capsys, "commands", str(path))
    assert code == 2 and out == "" and "sentence 1" in err and "Claw" in err
    path.write_text('{"left_grasp": {"PoS": -1}}\n')
    code, out, err = run(capsys, "commands", str(path))
    assert code == 2 and out == "" and ":1" in err


def test_grammar_command_prints_and_validates(tmp_path, capsys):
    code, out, _ = run(capsys, "grammar", "pmacfg")
    assert code == 0 and out.startswith("start HP\nsentence 'LeftHand' @left_grasp")
    bad = tmp_path / "bad.macfg"
    bad.write_text("start HP\nHP -> H AP [0.7]\nH -> @hand\nAP -> @x\n")
    code, out, err = run(capsys, "grammar", str(bad))
    assert code == 2 and out == "" and f"{bad}:2: probabilities of HP sum to 0.7" in err


def test_trees_follow_prints_as_it_goes_and_stops_on_error(tmp_path, capsys):
    path = tmp_path / "s.txt"
    path.write_text("LeftHand Grasp Knife\nKnife FinishedCut Eggplant\nLeftHand Ungrasp Knife\n")
    code, out, err = run(capsys, "trees", str(path), "--follow")
    assert code == 2 and out == "(HP (H LeftHand) (AP (A Grasp1) (O Knife)))\n" and "observation 1" in err
    code, out, err = run(capsys, "trees", str(path), "--follow", "--lenient")
    assert code == 1 and out.splitlines()[-1] == "(H LeftHand) (O Knife)" and "lenient" in err
    code, out, err = run(capsys, "trees", str(path), "--follow", "--commands")
    assert code == 2 and "does not combine" in err


CORPUS = Path(__file__).resolve().parents[1] / "corpus" / "visual_sentences"


def test_action_ending_in_a_digit_is_refused_by_trees_and_commands_alike(tmp_path, capsys):
    """issue 21: ``commands`` read action ``Cut2`` as ``Cut(…)`` (a trailing number is a leaf's
    occurrence) while ``trees`` refused it; now both refuse it with the same reason."""
    stream = tmp_path / "cut2.txt"
    stream.write_text("LeftHand Grasp Knife\nRightHand Grasp Tofu\nKnife Cut2 Tofu\n")
    reasons = []
    for argv in (["trees", str(stream)], ["trees", str(stream), "--commands"],
                 ["commands", str(CORPUS / "action-ends-in-digit.jsonl")]):
        code, out, err = run(capsys, *argv)
        assert code == 2 and out == "" and "Traceback" not in err, (argv, code, err)
        assert "'Cut2' ends in a digit" in err
        reasons.append(err.split("'Cut2' ", 1)[1].split(")", 1)[0])   # trees adds "; the forest is unchanged"
    assert len(set(reasons)) == 1, reasons


def test_commands_normalises_huge_finite_masses(tmp_path, capsys):
    """``{"PoS": 1e308, "PrS": 1e308}`` overflowed the mass sum (a traceback); it is the even
    belief ``{"PoS": 0.5, "PrS": 0.5}`` and gives the same trees and probabilities."""
    huge = CORPUS / "belief-sum-overflows.jsonl"
    record = json.loads(huge.read_text())
    record["left_grasp"] = {"PoS": 0.5, "PrS": 0.5}
    even = tmp_path / "even.jsonl"
    even.write_text(json.dumps(record) + "\n")
    code, out, err = run(capsys, "commands", str(huge), "--json", "--k", "3")
    assert code == 0 and err == ""
    code2, out2, _ = run(capsys, "commands", str(even), "--json", "--k", "3")
    assert code2 == 0 and out == out2


def test_empty_inputs_agree(tmp_path, capsys):
    """issue 21: an empty stream is valid input for trees, commands and deduce alike (an episode
    with no observations), as a pipe from a perception run that saw nothing is."""
    empty = tmp_path / "empty.txt"
    empty.write_text("# nothing observed\n\n")
    assert run(capsys, "trees", str(empty)) == (0, "", "")
    assert run(capsys, "commands", str(empty)) == (0, "", "")
    code, out, err = run(capsys, "deduce", str(empty))
    assert (code, err) == (0, "") and out == "state after 0 of 0 actions: 0 facts, 0 observed, 0 hidden\n"
    code, out, err = run(capsys, "deduce", str(empty), "--json")
    assert code == 0 and json.loads(out) == {"observed": [], "hidden": [], "final": []}


@pytest.mark.parametrize("text", [
    None,                                                      # the corpus itself
    'not json\n',
    '{"left_grasp": {"PoS": 1.5}, "left_object": "knife"}\n',
    ('# a comment\n\n{"left_grasp": {"PoS": 1}, "left_object": {"Knife": 1}, "action": {"Cut": 1}, '
     '"right_grasp": {"PrS": 1}, "right_object": {"Tofu": NaN}}\n'),
])
def test_commands_from_stdin_read_like_a_file(capsys, monkeypatch, tmp_path, text):
    """`mirror commands -` goes through the same JSONL reader as a file: same output, and the
    same message for bad input (only the source name differs)."""
    import io
    path = SEQUENCES / "visual_sentences.jsonl" if text is None else tmp_path / "in.jsonl"
    if text is not None:
        path.write_text(text, encoding="utf-8")
    rc_file = main(["commands", str(path), "--json"])
    from_file = capsys.readouterr()
    monkeypatch.setattr("sys.stdin", io.StringIO(path.read_text(encoding="utf-8")))
    rc_stdin = main(["commands", "-", "--json"])
    from_stdin = capsys.readouterr()
    assert rc_file == rc_stdin
    assert from_stdin.out == from_file.out
    assert from_stdin.err == from_file.err.replace(str(path), "<stdin>")
    assert (text is None) == (rc_file == 0)


def test_trees_warnings_are_the_clis_warning_lines(tmp_path, capsys):
    """An action the look-up table lacks is warned once, as ``reasoner.cli.warning_line`` words
    it (the CLI's one home for the prefix), in batch and --follow; the module never writes the
    prefix itself."""
    from reasoner.cli import WARNING_PREFIX, warning_line
    from reasoner.macfg import cli as macfg_cli
    path = tmp_path / "paint.txt"
    path.write_text("LeftHand Grasp Brush\nBrush Paint Wall\nBrush Paint Door\n")
    want = warning_line("action 'Paint' is not in the look-up table; treated as constructive")
    for extra in ((), ("--follow",)):
        code, out, err = run(capsys, "trees", str(path), "--format", "penn", *extra)
        assert code == 0 and len(out.splitlines()) == 3, extra
        assert err == want, extra
    assert WARNING_PREFIX not in Path(macfg_cli.__file__).read_text(encoding="utf-8")
