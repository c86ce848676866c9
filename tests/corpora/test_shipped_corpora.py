"""Every shipped corpus file (corpora/**) passes every command that reads its format (issue 25),
and the action words of the shipped streams and lexicons are all in the one action table.

A file no command reads is listed in NOT_READ with the reason; a new file in corpora/ that is in
neither list fails ``test_every_corpus_file_is_covered``."""
from __future__ import annotations

import re
import warnings
from fnmatch import fnmatch
from pathlib import Path

import pytest

from reasoner.cli import main
from reasoner.macfg import default_action_table
from reasoner.streams import triplets_from_text

ROOT = Path(__file__).resolve().parents[2]
CORPORA = ROOT / "corpora"
SEED = str(CORPORA / "maniac" / "seed.ccg")

# pattern (relative to corpora/) -> the commands that read that format: (argv with {f} for the
# file and {tmp} for a scratch folder, the exit codes that mean "accepted")
READERS: dict[str, list[tuple[list[str], tuple[int, ...]]]] = {
    "sequences/*.txt": [
        (["trees", "{f}", "--format", "penn"], (0,)),
        (["trees", "{f}", "--commands", "--default-grasp", "PoS"], (0,)),
        (["deduce", "--lexicon", SEED, "{f}"], (0,)),
        (["observe", "replay", "{f}"], (0,)),
        (["treebank", "{f}", "-o", "{tmp}/bank.treebank"], (0,)),
    ],
    "sequences/lab.treebank": [(["treebank", "--check", "{f}"], (0,))],
    "sequences/visual_sentences.jsonl": [(["commands", "{f}"], (0,)), (["commands", "--json", "{f}"], (0,))],
    "maniac/seed.ccg": [(["parse", "--lexicon", "{f}", "knife cut cucumber"], (0,))],
    "maniac/seed-syntax.ccg": [(["parse", "--lexicon", "{f}", "knife cut cucumber"], (0,))],
    # an include file of kind statements (no words): a lexicon that loads, with nothing to parse
    "maniac/kinds.ccg": [(["repl", "--lexicon", "{f}"], (0,))],
    # the instruction grammar (no nouns: mirror instruct adds the mind lexicon's objects): loads, and
    # instruct reads an instruction with it
    "instructions/english.ccg": [(["repl", "--lexicon", "{f}"], (0,)),
                                 (["instruct", "cut the tomato with the knife then put it on the plate"], (0,))],
    # the syntax-only seed for learning the instruction lexicon (no verbs, no nouns): loads
    "instructions/seed-syntax.ccg": [(["repl", "--lexicon", "{f}"], (0,))],
    "instructions/recipes/*.txt": [(["instruct", "--recipe", "{f}"], (0,))],
    # exit 1: some examples do not match the annotation (a result, not a rejection of the file)
    "maniac/train.jsonl": [(["evaluate", SEED, "{f}"], (0, 1))],
    "maniac/test_chains.jsonl": [(["evaluate", SEED, "{f}"], (0, 1))],
    # exit 1: not every pair ranks its expected action first (the README's measured result)
    "language/obvious_pairs.tsv": [(["language", "pairs", "{f}"], (0, 1))],
    "language/describe_inputs.jsonl": [
        (["describe", "{f}", "--references", str(CORPORA / "language" / "describe_references.tsv"), "--no-corpus"], (0,))],
    "language/describe_references.tsv": [
        (["describe", str(CORPORA / "language" / "describe_inputs.jsonl"), "--references", "{f}", "--no-corpus"], (0,))],
    "language/evidence/features_*.jsonl": [(["language", "em", "{f}", "--iterations", "1"], (0,))],
}

NOT_READ = {
    "README.md": "documentation",
    "*/README.md": "documentation",
    "maniac/make_corpora.py": "the script that wrote train.jsonl and test_chains.jsonl (run by the maniac tests)",
    "instructions/pairs.jsonl": "instruction-meaning pairs, read by reasoner.instruct_learn (tests/instruct, "
                                "benchmarks/bench_instruct.py)",
    "instructions/make_pairs.py": "the script that wrote instructions/pairs.jsonl",
    "language/evidence/*.txt": "recorded command output (the README's evidence), not an input format",
    "language/evidence/*.json": "recorded command output (the README's evidence), not an input format",
    "language/evidence/*.png": "a recorded figure",
}


def corpus_files() -> list[str]:
    return sorted(str(p.relative_to(CORPORA)) for p in CORPORA.rglob("*") if p.is_file()
                  and "__pycache__" not in p.parts)


def cases() -> list[tuple[str, list[str], tuple[int, ...]]]:
    out = []
    for rel in corpus_files():
        for pattern, readers in READERS.items():
            if fnmatch(rel, pattern):
                out.extend((rel, argv, codes) for argv, codes in readers)
    return out


def test_every_corpus_file_is_covered():
    uncovered = [rel for rel in corpus_files()
                 if not any(fnmatch(rel, p) for p in READERS) and not any(fnmatch(rel, p) for p in NOT_READ)]
    assert uncovered == [], "add these corpus files to READERS (or NOT_READ with the reason)"


@pytest.mark.parametrize(("rel", "argv", "codes"), cases(), ids=lambda v: v if isinstance(v, str) else None)
def test_corpus_file_passes_command(rel, argv, codes, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("sys.stdin", open("/dev/null"))
    args = [a.replace("{f}", str(CORPORA / rel)).replace("{tmp}", str(tmp_path)) for a in argv]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            code = main(args)
        except SystemExit as exc:
            code = exc.code
    out, err = capsys.readouterr()
    assert code in codes, (args, code, err[-1500:])
    assert "Traceback" not in err and (out.strip() or args[0] == "repl"), (args, err[-1500:])
    unknown = [str(w.message) for w in caught if "not in the look-up table" in str(w.message)]
    assert "not in the look-up table" not in err and unknown == [], (args, unknown or err)


def test_action_words_of_the_shipped_files_are_in_the_table():
    table = default_action_table()
    words = set()
    for path in (CORPORA / "sequences").glob("*.txt"):
        words |= {t.action for t in triplets_from_text(path.read_text(encoding="utf-8"), source=str(path))}
    for path in (CORPORA / "maniac").glob("*.ccg"):
        words |= set(re.findall(r"^([A-Za-z_]+) := \(AP\\NP\)/NP", path.read_text(encoding="utf-8"), re.M))
    assert sorted(w for w in words if table.kind(w) is None) == []


def test_table_is_case_insensitive_with_forms_and_undo():
    table = default_action_table()
    assert table.kind("cut") == table.kind("CUT") == table.kind("cutting") == "constructive"
    assert table.constructive_of("finishedcut") == "Cut" and table.destructive_of("cutting") == "FinishedCut"
    assert table.kind("take_down") == "destructive" and table.undoes("Take_down")
    assert table.destructive_of("put_on_top") is None  # take_down is never added after a planned put_on_top
    assert table.same("Chopping", "chop") and not table.same("chop", "cut")


def test_no_spec_citation_in_shipped_files_or_help():
    """No SPEC ships with the project: the corpora and every --help cite the thesis's sections."""
    import argparse

    from reasoner.cli import build_parser
    cited = [rel for rel in corpus_files() if not rel.endswith(".png")
             and "SPEC" in (CORPORA / rel).read_text(encoding="utf-8")]
    assert cited == []

    def helps(parser, name):
        yield name, parser.format_help()
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for sub_name, sub in action.choices.items():
                    yield from helps(sub, f"{name} {sub_name}")
    assert [name for name, text in helps(build_parser(), "mirror") if "SPEC" in text] == []
