"""Generalisation where users parse (issue 24 §3): a learned lexicon's ``generalize wordnet``
directive makes ``mirror parse``, ``Mind.observe``, the REPL and ``mirror evaluate`` give an
unseen verb the entry of its nearest known WordNet relative, marked with its source."""
import json
import warnings

import pytest

from reasoner.ccg import Lexicon, parse
from reasoner.ccg.generalize import GeneralizationWarning
from reasoner.cli import main
from reasoner.errors import CCGParseError, LearningError, LexiconError

from .conftest import CORPUS, wordnet_or_skip
from .test_generalize import LEARNED

DIRECTED = LEARNED.replace("start AP\n", "start AP\ngeneralize wordnet\n")
SENTENCE = "object_9 slicing object_10"


@pytest.fixture(scope="module")
def learned_file(tmp_path_factory, small):
    """``mirror learn`` on the 16-example corpus (the CLI as a user runs it)."""
    wordnet_or_skip()
    from reasoner.ccg.training import write_examples
    d = tmp_path_factory.mktemp("learned")
    write_examples(d / "train.jsonl", small)
    out = d / "L.ccg"
    assert main(["learn", str(d / "train.jsonl"), "--seed-lexicon", str(CORPUS / "seed-syntax.ccg"),
                 "-o", str(out), "--epochs", "2", "--seed", "1"]) == 0
    return out


def test_directive_reads_and_writes_back():
    lex = Lexicon.from_text(DIRECTED)
    assert lex.generalize == "wordnet"
    assert "\ngeneralize wordnet\n" in lex.to_text()
    assert Lexicon.from_text(lex.to_text()) == lex
    assert Lexicon.from_text(LEARNED).generalize is None
    assert lex.with_generalize(None).generalize is None and "generalize" not in lex.with_generalize(None).to_text()


def test_directive_naming_an_unknown_resource_is_a_located_error():
    with pytest.raises(LexiconError) as info:
        Lexicon.from_text("type N : e\ngeneralize thesaurus\n")
    err = info.value
    assert "unknown generalisation 'thesaurus' (known: wordnet)" in err.message
    assert (err.line, err.column) == (2, 12)
    with pytest.raises(LexiconError):
        Lexicon().with_generalize("thesaurus")
    with pytest.raises(LearningError):
        from reasoner.ccg.learner import LearnConfig
        LearnConfig(generalize="thesaurus")


def test_directive_in_an_included_file_applies(tmp_path):
    (tmp_path / "inc.ccg").write_text("generalize wordnet\n")
    (tmp_path / "main.ccg").write_text('include "inc.ccg"\n' + LEARNED)
    assert Lexicon.load(tmp_path / "main.ccg").generalize == "wordnet"


def test_parse_gives_an_unseen_verb_its_relatives_meaning():
    wordnet_or_skip()
    lex = Lexicon.from_text(DIRECTED)
    (best,) = parse(lex, SENTENCE, k=1)
    assert str(best.semantics) == "slicing(object_9,object_10) -> divided(object_10)"
    (e,) = best.generalised
    assert e.word == "slicing" and e.provenance.startswith("generalised from cutting via WordNet (hyponym")
    assert e.weight < max(x.weight for x in lex.entries if x.word == "cutting")
    assert best.to_dict()["generalised"][0]["provenance"] == e.provenance
    # written words are untouched and carry no provenance
    (known,) = parse(lex, "object_9 cutting object_10", k=1)
    assert known.generalised == () and "generalised" not in known.to_dict()


def test_without_the_directive_or_switched_off_unknown_words_are_errors():
    lex = Lexicon.from_text(DIRECTED)
    with pytest.raises(CCGParseError, match="no lexical entry for 'slicing'"):
        parse(lex, SENTENCE, generalize=False)
    with pytest.raises(CCGParseError, match="no lexical entry for 'slicing'"):
        parse(Lexicon.from_text(LEARNED), SENTENCE)


def test_unavailable_wordnet_warns_once_and_unknown_words_stay_errors(tmp_path, monkeypatch):
    monkeypatch.setenv("MIRROR_WORDNET", str(tmp_path / "no-wordnet"))
    lex = Lexicon.from_text(DIRECTED)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for sentence in (SENTENCE, "object_9 dicing object_10"):
            with pytest.raises(CCGParseError, match="no lexical entry"):
                parse(lex, sentence)
        (best,) = parse(lex, "object_9 cutting object_10", k=1)     # known words still parse
    got = [w for w in caught if issubclass(w.category, GeneralizationWarning)]
    assert len(got) == 1 and "needs WordNet, which is not available" in str(got[0].message)
    assert str(best.semantics) == "cutting(object_9,object_10) -> divided(object_10)"


def test_mirror_learn_writes_the_directive_and_parse_uses_it(learned_file, tmp_path, capsys):
    """The issue's done-when check, on the 16-example corpus."""
    assert Lexicon.load(learned_file).generalize == "wordnet"
    capsys.readouterr()
    assert main(["parse", "--lexicon", str(learned_file), SENTENCE]) == 0
    out = capsys.readouterr().out
    assert "1. slicing(object_9,object_10) -> divided(object_10)" in out
    assert "slicing: generalised from cutting via WordNet" in out
    assert main(["parse", "--lexicon", str(learned_file), "--json", SENTENCE]) == 0
    (p,) = json.loads(capsys.readouterr().out)["parses"]
    assert p["generalised"][0]["word"] == "slicing"
    assert main(["parse", "--lexicon", str(learned_file), "--no-generalize", SENTENCE]) == 2
    cap = capsys.readouterr()
    assert cap.out == "" and "no lexical entry for 'slicing'" in cap.err
    off = tmp_path / "off.ccg"
    jsonl = learned_file.parent / "train.jsonl"
    assert main(["learn", str(jsonl), "--seed-lexicon", str(CORPUS / "seed-syntax.ccg"), "-o", str(off),
                 "--epochs", "1", "--no-generalize"]) == 0
    assert Lexicon.load(off).generalize is None


def test_mind_observe_generalises_and_the_meaning_entails_divided(learned_file):
    from reasoner import Mind
    from reasoner.errors import ReasoningError
    from reasoner.observations import Triplet
    seen = [Triplet(subject="object_9", action="slicing", patient="object_10")]
    mind = Mind(learned_file)
    episode = mind.observe(seen)
    assert [str(s) for s in episode.semantics] == ["slicing(object_9,object_10) -> divided(object_10)"]
    assert episode.generalised and episode.generalised[0].startswith("slicing: generalised from cutting")
    assert mind.query("divided(object_10)").holds
    with pytest.raises(ReasoningError, match="no lexical entry for 'slicing'"):
        Mind(learned_file, generalize=False).observe(seen)


def test_repl_parse_marks_generalised_words(learned_file):
    from reasoner.repl import Session
    out = Session.start(str(learned_file)).run(f"parse {SENTENCE}")
    assert "slicing(object_9,object_10) -> divided(object_10)" in out
    assert "slicing: generalised from cutting via WordNet" in out
    with pytest.raises(CCGParseError):
        Session.start(str(learned_file), generalize=False).run(f"parse {SENTENCE}")


def test_evaluate_follows_the_directive_and_can_switch_it_off(learned_file, tmp_path, capsys):
    test = tmp_path / "t.jsonl"
    test.write_text(json.dumps({"id": "s", "tokens": SENTENCE.split(),
                                "semantics": "slicing(object_9,object_10) -> divided(object_10)"}) + "\n")
    capsys.readouterr()
    assert main(["evaluate", str(learned_file), str(test), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["summary"]["exact"] == 1 and "from cutting via WordNet" in res["outcomes"][0]["generalised"][0]
    assert main(["evaluate", str(learned_file), str(test), "--json", "--no-generalize"]) == 1
    res = json.loads(capsys.readouterr().out)
    assert res["summary"]["parsed"] == 0 and "no lexical entry" in res["outcomes"][0]["error"]


def test_evaluate_help_documents_its_arguments(capsys):
    with pytest.raises(SystemExit) as info:
        main(["evaluate", "--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert "LEXICON TEST.jsonl" in out and "--no-generalize" in out and "EVALUATOR" in out
    assert " rest" not in out


def test_a_word_spelt_like_the_keyword_is_quoted_and_round_trips():
    lex = Lexicon.from_text(LEARNED).add("generalize", "N", "generalize_thing")
    assert '"generalize" := N : generalize_thing' in lex.to_text()
    back = Lexicon.from_text(lex.to_text())
    assert back == lex and back.generalize is None


def test_the_perceptron_update_generalises_too(small, tmp_path, capsys):
    """`mirror learn --update perceptron` keeps no template-less generator of the seed (an
    unseen verb would take its syntax with no meaning, '1. AP', before WordNet is tried)."""
    wordnet_or_skip()
    from reasoner.ccg.training import write_examples
    write_examples(tmp_path / "train.jsonl", small)
    out = tmp_path / "P.ccg"
    assert main(["learn", str(tmp_path / "train.jsonl"), "--seed-lexicon", str(CORPUS / "seed-syntax.ccg"),
                 "-o", str(out), "--update", "perceptron", "--epochs", "2"]) == 0
    learned = Lexicon.load(out)
    assert all(g.template is not None for g in learned.generators)
    capsys.readouterr()
    assert main(["parse", "--lexicon", str(out), SENTENCE]) == 0
    text = capsys.readouterr().out
    assert "1. slicing(object_9,object_10) -> divided(object_10)" in text
    assert "slicing: generalised from" in text
