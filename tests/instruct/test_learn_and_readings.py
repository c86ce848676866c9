"""Issue 27 items 3 and 4: the instruction lexicon learned from (instruction, meaning) pairs with
the CCG learner, its generalisation to unseen verbs through WordNet, readings with their
probabilities, and the REPL's ``instruct``."""
from __future__ import annotations

import json

import pytest

from reasoner import Mind
from reasoner.errors import ValidationError
from reasoner.instruct import InstructionError, describe, read_instruction
from reasoner.instruct_learn import CORPUS, evaluate, learn_instructions, read_pairs
from reasoner.repl import Session

wordnet = pytest.importorskip("reasoner.wordnet")
try:
    wordnet.open_wordnet()
    HAVE_WORDNET = True
except Exception:   # noqa: BLE001 - the database is a system package
    HAVE_WORDNET = False
needs_wordnet = pytest.mark.skipif(not HAVE_WORDNET, reason="WordNet (wordnet-base) is not installed")


@pytest.fixture(scope="module")
def mind():
    return Mind()


@pytest.fixture(scope="module")
def pairs():
    return read_pairs()


@pytest.fixture(scope="module")
def learned(mind, pairs):
    train = [p for p in pairs if p.split == "train"][::3]   # a third of the training split: fast
    return learn_instructions(mind, train, epochs=2)


def test_corpus_is_split_by_verb(pairs):
    assert len(pairs) >= 200
    train_verbs = {v for p in pairs if p.split == "train" for v in p.verbs}
    for p in pairs:
        if p.split == "test":
            assert set(p.verbs) - train_verbs, p.id   # every held-out pair has a verb training lacks


def test_learned_lexicon_has_the_verbs_and_no_objects(learned):
    lex = learned.lexicon
    assert lex.generalize == "wordnet"
    assert {str(e.semantics) for e in lex.entries_for("cut")} == {"\\x.divided(x)"}
    assert any(str(e.category) == "(S/PP)/NP" for e in lex.entries_for("put"))
    assert not lex.entries_for("tomato")      # the Mind's objects are added where it is used
    assert learned.underivable == ()


def test_learned_lexicon_reads_training_sentences(mind, learned):
    ins = read_instruction(mind, "cut the tomato and put it on the plate", grammar=learned.lexicon)
    assert str(ins.meaning) == "divided(tomato) & on_top(tomato,plate)"


@needs_wordnet
def test_unseen_verbs_generalise_through_wordnet(mind, learned):
    ins = read_instruction(mind, "dice the onion, then lay it on the tray", grammar=learned.lexicon)
    assert str(ins.meaning) == "then(divided(onion),on_top(onion,tray))"
    assert any(g.startswith("dice := S/NP") and "from cut" in g for g in ins.generalised)
    assert any(g.startswith("lay := (S/PP)/NP") for g in ins.generalised)


@needs_wordnet
def test_held_out_accuracy_is_measured_by_exact_match(mind, pairs, learned):
    test = [p for p in pairs if p.split == "test" and "tuck" not in p.verbs][:12]
    scored = evaluate(mind, test, learned.lexicon)
    assert all(s.correct for s in scored), [(s.pair.text, s.meaning, s.error) for s in scored if not s.correct]


@needs_wordnet
def test_verb_without_wordnet_relative_is_an_unknown_word(mind, learned):
    with pytest.raises(InstructionError) as err:
        read_instruction(mind, "tuck the egg in the jar", grammar=learned.lexicon)
    assert "unknown word 'tuck'" in err.value.message and "WordNet relates it to none" in err.value.message
    assert err.value.column == 1


def test_no_generalisation_without_the_directive(mind, learned):
    with pytest.raises(InstructionError, match="unknown word 'dice'"):
        read_instruction(mind, "dice the onion", grammar=learned.lexicon.with_generalize(None))


def test_without_wordnet_one_warning_and_the_verb_stays_unknown(mind, learned, monkeypatch, tmp_path):
    """The directive naming an unavailable WordNet: one warning (the generalisation's one opener),
    then the unseen verb is an unknown word as without the directive."""
    import warnings

    from reasoner.ccg import generalize
    from reasoner.ccg.generalize import GeneralizationWarning
    monkeypatch.setenv("MIRROR_WORDNET", str(tmp_path / "no-wordnet"))
    monkeypatch.setattr(generalize, "_UNAVAILABLE", {})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for _ in range(2):
            with pytest.raises(InstructionError, match="unknown word 'dice'"):
                read_instruction(mind, "dice the onion", grammar=learned.lexicon)
    said = [w for w in caught if issubclass(w.category, GeneralizationWarning)]
    assert len(said) == 1 and "needs WordNet, which is not available" in str(said[0].message)


def test_ambiguous_place_lists_both_readings_and_takes_the_afforded_one(mind):
    ins = read_instruction(mind, "move the cup to the tray")
    assert ins.readings == 2 and len(ins.alternatives) == 2
    by_meaning = {r.meaning: r for r in ins.alternatives}
    assert by_meaning["on_top(cup,tray)"].taken
    assert "tray is a surface, not a container" in by_meaning["contained(tray,cup)"].unafforded
    assert sum(r.probability for r in ins.alternatives) == pytest.approx(1.0)
    assert str(ins.meaning) == "on_top(cup,tray)"
    text = describe(ins)
    assert "ambiguous: 2 readings" in text and "P=0.500" in text
    data = ins.to_json()
    assert [a["taken"] for a in data["alternatives"]].count(True) == 1


def test_learning_weights_the_readings(mind, learned):
    # the training pairs read "to the tray" as on_top: the learned weights prefer that reading
    ins = read_instruction(mind, "move the cup to the bowl", grammar=learned.lexicon)
    best = max(ins.alternatives, key=lambda r: r.probability)
    assert best.meaning == "on_top(cup,bowl)" and best.probability > 0.5


def test_corpus_errors_name_the_line(tmp_path):
    bad = tmp_path / "pairs.jsonl"
    good = {"id": "a", "text": "cut the tomato", "semantics": "divided(tomato)", "verbs": ["cut"], "split": "train"}
    bad.write_text(json.dumps(good) + "\n" + json.dumps(dict(good, id="b", split="dev")) + "\n")
    with pytest.raises(ValidationError, match="split 'dev'") as err:
        read_pairs(bad)
    assert err.value.line == 2
    bad.write_text(json.dumps(dict(good, semantics="divided(")) + "\n")
    with pytest.raises(ValidationError, match="does not read"):
        read_pairs(bad)
    bad.write_text(json.dumps(good) + "\n" + json.dumps(good) + "\n")
    with pytest.raises(ValidationError, match="repeated"):
        read_pairs(bad)


def test_corpus_file_exists():
    assert CORPUS.exists()


def test_repl_instruct_shows_readings_and_plan():
    s = Session.start()
    out = s.run("instruct move the cup to the tray")
    assert "ambiguous: 2 readings" in out and "Put_on_top(cup, tray)" in out
    out = s.run("instruct uncover the ball | bowl")
    assert "objects: ball, bowl" in out and "Uncover(bowl, ball)" in out
    with pytest.raises(ValidationError, match="usage: instruct"):
        s.run("instruct  ")


COORDINATION_AND_ELLIPSIS = [
    ("cut the tomato and the cucumber", "divided(tomato) & divided(cucumber)", ()),
    ("put the apple and the lemon in the bowl", "contained(bowl,apple) & contained(bowl,lemon)", ()),
    # "them" is every coordinated patient, "it" the first
    ("cut the tomato and the cucumber then put them on the plate",
     "then((divided(tomato) & divided(cucumber)),(on_top(tomato,plate) & on_top(cucumber,plate)))",
     ("them (column 42) -> tomato and cucumber",)),
    ("cut the tomato and the cucumber then put it on the plate",
     "then((divided(tomato) & divided(cucumber)),on_top(tomato,plate))", ("it (column 42) -> tomato",)),
    # ellipsis: the verb (and, when the clause says no more, its place) of the clause before
    ("Put the apple in the bowl. Then the lemon.", "then(contained(bowl,apple),contained(bowl,lemon))",
     ("ellipsis (column 33) -> put the lemon in the bowl",)),
    ("put the apple in the bowl then the lemon in the jar", "then(contained(bowl,apple),contained(jar,lemon))",
     ("ellipsis (column 32) -> put the lemon in the jar",)),
    ("Cut the tomato, then the cucumber.", "then(divided(tomato),divided(cucumber))",
     ("ellipsis (column 22) -> cut the cucumber",)),
    # the object of a filled-in clause is the patient "it" refers to
    ("Put the tomato on the plate. Then the cucumber. Cut it.",
     "then(on_top(tomato,plate),then(on_top(cucumber,plate),divided(cucumber)))",
     ("ellipsis (column 35) -> put the cucumber on the plate", "it (column 53) -> cucumber")),
    # a sentence starting with "Then" after a full stop: one "then" (was: cannot place 'then then')
    ("Cut the tomato. Then put it in the bowl.", "then(divided(tomato),contained(bowl,tomato))",
     ("it (column 26) -> tomato",)),
]


@pytest.mark.parametrize("text,meaning,notes", COORDINATION_AND_ELLIPSIS)
def test_coordination_them_and_ellipsis(mind, text, meaning, notes):
    ins = read_instruction(mind, text)
    assert str(ins.meaning) == meaning and ins.readings == 1
    assert ins.referents == notes


def test_ellipsis_needs_a_verb_before(mind):
    with pytest.raises(InstructionError, match="cannot read the instruction 'then the lemon'"):
        read_instruction(mind, "then the lemon")
    with pytest.raises(InstructionError, match="'then then'"):   # typed twice: still an error
        read_instruction(mind, "cut the tomato then then push it")


UNTIL = [
    ("push the bowl until it is on the tray", "moved(bowl) & on_top(bowl,tray)"),
    ("move the cup until it is in the box then cut the tomato", "then((moved(cup) & contained(box,cup)),divided(tomato))"),
    # the state the verb reaches anyway is said once
    ("chop the carrot until it is divided", "divided(carrot)"),
    ("uncover the ball until it is visible", "appear(ball)"),
]


@pytest.mark.parametrize("text,meaning", UNTIL)
def test_until_adds_the_state_to_reach(mind, text, meaning):
    ins = read_instruction(mind, text)
    assert str(ins.meaning) == meaning and ins.readings == 1


def test_until_plans_the_state(mind):
    from reasoner.instruct import instruct
    out = instruct(mind, "push the bowl until it is on the tray")
    assert [str(c) for c in out.plan.commands][-1] == "Put_on_top(bowl, tray)"
